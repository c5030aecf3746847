// Direct light by shadow rays (direct_light.h).
#include "trace/direct_light.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "common/rng.h"
#include "common/sobol.h"
#include "common/vec.h"
#include "disc_math.h"
#include "trace/surface_start.h"

namespace tpde {
namespace {

double lum(const std::array<float, 3>& c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }
double lum(const std::array<double, 3>& c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

float3 about(float3 a, float cos_t, float phi) {
  float3 t, b;
  dev::tp_basis(a, &t, &b);
  const float sin_t = std::sqrt(std::max(0.f, 1.f - cos_t * cos_t));
  return normalize(t * (sin_t * std::cos(phi)) + b * (sin_t * std::sin(phi)) + a * cos_t);
}

float unit_float(uint32_t x) { return float(x >> 8) * (1.0f / 16777216.0f); }

RTCRayHit ray_hit(float3 o, float3 d, float tfar) {
  RTCRayHit rh{};
  rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z;
  rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
  rh.ray.tnear = 0.f, rh.ray.tfar = tfar, rh.ray.mask = 0xFFFFFFFFu, rh.ray.flags = 0, rh.ray.time = 0.f;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

}  // namespace

void DirectSides::append(const DirectSides& m) {
  auto cat = [](auto& a, const auto& b) { a.insert(a.end(), b.begin(), b.end()); };
  cat(e, m.e), cat(e_back, m.e_back), cat(se, m.se), cat(se_back, m.se_back);
  cat(samples, m.samples), cat(samples_back, m.samples_back);
  groups = std::max(groups, m.groups);
  cat(group_e, m.group_e), cat(group_e_back, m.group_e_back), cat(group_se, m.group_se);
  cat(group_se_back, m.group_se_back);
  cat(dir, m.dir), cat(dir_back, m.dir_back);
}

DirectSampling DirectSampling::for_target(uint64_t min_samples, double target_error) {
  DirectSampling s;
  s.min_samples = min_samples;
  const double share = target_error / std::sqrt(2.0);
  if (target_error > 0 && share < s.target_relative) {
    const double more = s.target_relative / share;
    s.target_relative = share;
    s.max_factor = uint32_t(std::min(double(1u << 16), std::ceil(double(s.max_factor) * more * more)));
  }
  return s;
}

DirectLight::DirectLight(const Scene& scene, const DistantLights& lights, bool two_sided_emitters, uint64_t seed,
                         const DirectSampling& sampling, float crease_degrees)
    : scene_(scene),
      rtc_(scene),
      lights_(lights),
      two_sided_(two_sided_emitters),
      seed_(seed),
      min_samples_(uint32_t((std::clamp<uint64_t>(sampling.min_samples, 1, 1u << 20) + kReplicates - 1) / kReplicates *
                            kReplicates)),
      max_samples_(
          uint32_t(std::min<uint64_t>(uint64_t(min_samples_) * std::max<uint32_t>(sampling.max_factor, 1), 1u << 30))),
      target_relative_(sampling.target_relative),
      cos_crease_(std::cos(crease_degrees * float(M_PI) / 180.f)) {
  hair_ = 1e-5f * std::max(scene.radius, 1e-30f);
  fn_ = scene.face_normals();
  prob_.assign(scene.triangles.size(), 0.0);
  for (const Material& m : scene.materials) glass_ = glass_ || m.transmits();
  for (uint32_t t = 0; t < scene.triangles.size(); ++t) {
    const Material& m = scene.materials[scene.triangles[t].material];
    const double power = lum(m.ke) * double(scene.area(t));
    if (!m.emits() || !(power > 0)) continue;
    total_ += power;
    emitters_.push_back(t);
    cdf_.push_back(total_);
  }
  for (size_t k = 0; k < emitters_.size(); ++k) prob_[emitters_[k]] = (cdf_[k] - (k ? cdf_[k - 1] : 0.0)) / total_;
  for (float c : lights_.sky) sky_ = sky_ || c > 0.f;
  if (!emitters_.empty() && !glass_) {
    Scene lamps;
    lamps.positions = scene.positions;
    for (uint32_t t : emitters_) lamps.triangles.push_back(scene.triangles[t]);
    emitter_rtc_ = std::make_unique<EmbreeScene>(lamps);
  }
  cos_sun_ = std::cos(lights_.sun_half_angle);
}

std::array<float, 3> DirectLight::transmittance(float3 o, float3 d, float tfar) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ++rays_;
  if (!glass_) {
    RTCRay r = ray_hit(o, d, tfar).ray;
    rtcOccluded1(rtc_.get(), &ctx, &r);
    const float pass = r.tfar == -INFINITY ? 0.f : 1.f;
    return {pass, pass, pass};
  }
  std::array<float, 3> tr{1.f, 1.f, 1.f};
  for (int layer = 0; layer < 64; ++layer) {
    RTCRayHit rh = ray_hit(o, d, tfar);
    rtcIntersect1(rtc_.get(), &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return tr;
    const Material& m = scene_.materials[scene_.triangles[rh.hit.primID].material];
    if (!m.transmits()) return {0.f, 0.f, 0.f};
    for (int c = 0; c < 3; ++c) tr[size_t(c)] *= m.transmit[size_t(c)];
    // On past the pane: a hair behind its plane along its normal (along the ray, a grazing ray
    // would stay within the hair of the pane and meet it again).
    const float t = rh.ray.tfar;
    const float cos_pane = std::max(std::fabs(dot(fn_[rh.hit.primID], d)), 1e-3f);
    o = o + d * (t + hair_ / cos_pane);
    tfar -= t + hair_ / cos_pane;
    if (!(tfar > 0.f)) return tr;
  }
  return {0.f, 0.f, 0.f};
}

double DirectLight::light_pdf(uint32_t tri, float d, float cos_y) const {
  const double p = prob_[tri];
  if (!(p > 0) || !(cos_y > 0)) return 0;
  return p / double(scene_.area(tri)) * double(d) * double(d) / double(cos_y);
}

void DirectLight::cosine_light(float3 o, float3 n, float3 w, std::array<double, 3>& e, double* ge) const {
  // Adds a[c] x k to e, and to group g's part.
  auto add = [&](uint16_t g, const std::array<float, 3>& a, const std::array<double, 3>& k) {
    for (int c = 0; c < 3; ++c) {
      const double x = double(a[size_t(c)]) * k[size_t(c)];
      e[size_t(c)] += x;
      if (ge && g != LightGroups::kNone) ge[3 * g + c] += x;
    }
  };
  const uint16_t sky_group = groups_ ? groups_->sky() : LightGroups::kNone;
  auto tri_group = [&](uint32_t tri) { return groups_ ? groups_->of_triangle(tri) : LightGroups::kNone; };
  if (emitters_.empty() && !glass_) {
    // Only the sky to see: whether the ray leaves the scene (an occlusion ray is cheaper).
    if (dot(w, lights_.up) > 0.f && transmittance(o, w, INFINITY)[0] > 0.f)
      add(sky_group, lights_.sky, {M_PI, M_PI, M_PI});
    return;
  }
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  const double pb = double(dot(n, w)) / M_PI;
  if (emitter_rtc_ && !(sky_ && dot(w, lights_.up) > 0.f)) {
    // No sky to reach and no glass: only the nearest emitter along the ray can add, if nothing
    // stands before it.
    RTCRayHit rh = ray_hit(o, w, INFINITY);
    rtcIntersect1(emitter_rtc_->get(), &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return;
    const uint32_t tri = emitters_[rh.hit.primID];
    float cy = -dot(fn_[tri], w);
    if (two_sided_) cy = std::fabs(cy);
    if (!(cy > 0.f)) return;
    const float t = rh.ray.tfar;
    if (!(transmittance(o, w, t * (1.f - 1e-4f))[0] > 0.f)) return;
    const Material& m = scene_.materials[scene_.triangles[tri].material];
    const double pl = light_pdf(tri, t, cy), weight = pb * pb / (pb * pb + pl * pl);
    add(tri_group(tri), m.ke, {M_PI * weight, M_PI * weight, M_PI * weight});
    return;
  }
  std::array<double, 3> tr{1, 1, 1};
  float travelled = 0.f;
  for (int layer = 0; layer < 64; ++layer) {
    RTCRayHit rh = ray_hit(o, w, INFINITY);
    rtcIntersect1(rtc_.get(), &ctx, &rh);
    ++rays_;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
      if (dot(w, lights_.up) > 0.f) add(sky_group, lights_.sky, {M_PI * tr[0], M_PI * tr[1], M_PI * tr[2]});
      return;
    }
    const uint32_t tri = rh.hit.primID;
    travelled += rh.ray.tfar;
    const Material& m = scene_.materials[scene_.triangles[tri].material];
    if (m.emits() && prob_[tri] > 0) {
      float cy = -dot(fn_[tri], w);
      if (two_sided_) cy = std::fabs(cy);
      if (cy > 0.f) {
        const double pl = light_pdf(tri, travelled, cy), weight = pb * pb / (pb * pb + pl * pl);
        add(tri_group(tri), m.ke, {M_PI * weight * tr[0], M_PI * weight * tr[1], M_PI * weight * tr[2]});
      }
    }
    if (!m.transmits()) return;
    for (int c = 0; c < 3; ++c) tr[size_t(c)] *= double(m.transmit[size_t(c)]);
    const float past = hair_ / std::max(std::fabs(dot(fn_[tri], w)), 1e-3f);  // a hair behind the pane
    o = o + w * (rh.ray.tfar + past);
    travelled += past;
  }
}

void DirectLight::add_samples(Side& s, float3 x, float3 n, uint64_t v, int side, uint32_t from, uint32_t to,
                              double* gs) const {
  const size_t ng = gs && groups_ ? groups_->size() : 0;
  std::vector<double> ge(3 * ng);  // a sample's part of each group
  const uint64_t h =
      splitmix64_mix(seed_ * 0x9E3779B97F4A7C15ull ^ splitmix64_mix(2 * v + uint64_t(side) + 0x51ED2701ull));
  uint32_t scramble[kReplicates][kSobolDims];
  for (int j = 0; j < kReplicates; ++j)
    for (int d = 0; d < kSobolDims; ++d)
      scramble[j][d] = uint32_t(splitmix64_mix(h + uint64_t(j * kSobolDims + d)) >> 32);
  const float3 o = x;
  // A sample's part `a` of channel c, arriving from direction w.
  auto add_dir = [&s](float3 w, int c, double a) {
    s.dir[0][size_t(c)] += a * double(w.x), s.dir[1][size_t(c)] += a * double(w.y),
        s.dir[2][size_t(c)] += a * double(w.z);
  };
  for (uint32_t k = from; k < to; ++k) {
    const int rep = int(k % kReplicates);
    const std::array<uint32_t, kSobolDims> p = sobol32_point(k / kReplicates);
    float u[kSobolDims];
    for (int d = 0; d < kSobolDims; ++d) u[d] = unit_float(owen_scramble(p[size_t(d)], scramble[rep][d]));
    std::array<double, 3> e{0, 0, 0};
    std::fill(ge.begin(), ge.end(), 0.0);
    // A point on the emitters, by power.
    if (!emitters_.empty()) {
      const double pick = double(u[0]) * total_;
      const size_t j =
          std::min(emitters_.size() - 1, size_t(std::upper_bound(cdf_.begin(), cdf_.end(), pick) - cdf_.begin()));
      const uint32_t tri = emitters_[j];
      const Triangle& T = scene_.triangles[tri];
      float a = u[1], b = u[2];
      if (a + b > 1.f) a = 1.f - a, b = 1.f - b;
      const float3 p0 = scene_.positions[T.v[0]], p1 = scene_.positions[T.v[1]], p2 = scene_.positions[T.v[2]];
      const float3 dv = p0 + (p1 - p0) * a + (p2 - p0) * b - o;
      const float d = length(dv);
      if (d > 0.f) {
        const float3 w = dv * (1.f / d);
        const float cx = dot(n, w);
        float cy = -dot(fn_[tri], w);
        if (two_sided_) cy = std::fabs(cy);
        if (cx > 0.f && cy > 0.f) {
          const std::array<float, 3> tr = transmittance(o, w, d * (1.f - 1e-4f));
          if (tr[0] > 0.f || tr[1] > 0.f || tr[2] > 0.f) {
            const double pl = light_pdf(tri, d, cy), pb = double(cx) / M_PI;
            const double weight = pl * pl / (pl * pl + pb * pb) * double(cx) / pl;
            const std::array<float, 3>& ke = scene_.materials[T.material].ke;
            const uint16_t g = ng ? groups_->of_triangle(tri) : LightGroups::kNone;
            for (int c = 0; c < 3; ++c) {
              const double a = weight * double(ke[size_t(c)]) * double(tr[size_t(c)]);
              e[size_t(c)] += a;
              if (g != LightGroups::kNone) ge[3 * g + size_t(c)] += a;
              add_dir(w, c, a);
            }
          }
        }
      }
    }
    // A cosine direction: the emitters it sees (weighted against the point above) and the sky.
    {
      const float r2 = u[3], phi = 2.f * float(M_PI) * u[4];
      const float3 w = about(n, std::sqrt(std::max(0.f, 1.f - r2)), phi);
      const std::array<double, 3> before = e;
      cosine_light(o, n, w, e, ng ? ge.data() : nullptr);
      for (int c = 0; c < 3; ++c) add_dir(w, c, e[size_t(c)] - before[size_t(c)]);
    }
    // The sun: a direction in its cone (radiance E / (pi sin^2 a) over it, as emitters.cpp).
    if (lights_.sun) {
      const float w_cos = 1.f - u[5] * (1.f - cos_sun_);
      const float3 w = about(lights_.sun_dir, w_cos, 2.f * float(M_PI) * u[6]);
      const float cx = dot(n, w);
      if (cx > 0.f) {
        const std::array<float, 3> tr = transmittance(o, w, INFINITY);
        const double scale = 2.0 / (1.0 + double(cos_sun_)) * double(cx);
        const uint16_t g = ng ? groups_->sun() : LightGroups::kNone;
        for (int c = 0; c < 3; ++c) {
          const double a = scale * double(lights_.sun_irradiance[size_t(c)]) * double(tr[size_t(c)]);
          e[size_t(c)] += a;
          if (g != LightGroups::kNone) ge[3 * g + size_t(c)] += a;
          add_dir(w, c, a);
        }
      }
    }
    for (int c = 0; c < 3; ++c) s.sum[size_t(rep)][size_t(c)] += e[size_t(c)];
    for (size_t g = 0; g < ng; ++g)
      for (size_t c = 0; c < 3; ++c) gs[6 * g + c] += ge[3 * g + c], gs[6 * g + 3 + c] += ge[3 * g + c] * ge[3 * g + c];
    if (ng)
      for (size_t c = 0; c < 3; ++c) gs[6 * ng + c] += e[c] * e[c];
  }
  s.n = to;
}

DirectSides DirectLight::estimate(const SampleMesh& m, size_t first, const std::vector<uint8_t>& two_sided,
                                  ProgressSink progress) const {
  const size_t n = m.size() > first ? m.size() - first : 0;
  Progress prog("shadow rays", 2 * uint64_t(n), progress, "vertices");
  std::vector<Side> front(n), back(n);
  const size_t ng = groups_ ? groups_->size() : 0, gw = 6 * ng + 3;  // add_samples' group numbers a side
  std::vector<double> gfront(ng ? n * gw : 0), gback(ng ? n * gw : 0);
  auto gs = [&](std::vector<double>& a, size_t k) { return ng ? a.data() + k * gw : nullptr; };
  auto mean = [](const Side& s) {
    std::array<double, 3> e{0, 0, 0};
    for (int c = 0; c < 3; ++c) {
      for (int j = 0; j < kReplicates; ++j) e[size_t(c)] += s.sum[size_t(j)][size_t(c)];
      e[size_t(c)] = s.n ? e[size_t(c)] / s.n : 0.0;
    }
    return e;
  };
  // The spread of the replicates' means (each of s.n / kReplicates samples): the standard error of
  // their mean.
  auto stderr_of = [&](const Side& s) {
    std::array<double, 3> se{0, 0, 0};
    if (s.n < kReplicates) return se;
    const std::array<double, 3> mu = mean(s);
    const double per = double(s.n / kReplicates);
    for (int c = 0; c < 3; ++c) {
      double ss = 0;
      for (int j = 0; j < kReplicates; ++j) {
        const double d = s.sum[size_t(j)][size_t(c)] / per - mu[size_t(c)];
        ss += d * d;
      }
      se[size_t(c)] = std::sqrt(ss / double(kReplicates - 1) / double(kReplicates));
    }
    return se;
  };
  const bool any_back = !two_sided.empty();
  // Each side's rays start a hair off its surface and off the faces through the vertex (a crease,
  // a corner, a box's foot on the floor), on the side its free space lies.
  const std::vector<float3> inward = inward_directions(m, first);
  std::vector<float3> start(n), start_back(n);
  tbb::parallel_for(size_t(0), n, [&](size_t k) {
    const size_t v = first + k;
    const float hair = dev::tp_plane_tolerance(hair_, m.pos[v]);
    std::vector<uint32_t> near;
    rtc_.faces_near(scene_, m.pos[v], 4 * hair, near);
    start[k] = surface_start(scene_, fn_, near, m.pos[v], m.nrm[v], true, inward[v], hair, cos_crease_);
    add_samples(front[k], start[k], m.nrm[v], v, 0, 0, min_samples_, gs(gfront, k));
    if (any_back && two_sided[k]) {
      start_back[k] = surface_start(scene_, fn_, near, m.pos[v], m.nrm[v] * -1.f, false, inward[v], hair, cos_crease_);
      add_samples(back[k], start_back[k], m.nrm[v] * -1.f, v, 1, 0, min_samples_, gs(gback, k));
    }
    prog.add(1);
  });
  // More samples where the error is above the target: its share of the side's E, or of a tenth
  // of the mean over the sides, whichever is larger (dark sides do not take the most).
  double total = 0;
  size_t sides = 0;
  for (size_t k = 0; k < n; ++k) {
    total += lum(mean(front[k])), ++sides;
    if (back[k].n) total += lum(mean(back[k])), ++sides;
  }
  const double floor_e = sides ? 0.1 * total / double(sides) : 0.0;
  const uint32_t cap = max_samples_;
  tbb::parallel_for(size_t(0), n, [&](size_t k) {
    const size_t v = first + k;
    for (int side = 0; side < 2; ++side) {
      Side& s = side ? back[k] : front[k];
      if (!s.n) continue;
      const float3 nn = side ? m.nrm[v] * -1.f : m.nrm[v];
      while (s.n < cap && lum(stderr_of(s)) > target_relative_ * std::max(lum(mean(s)), floor_e))
        add_samples(s, side ? start_back[k] : start[k], nn, v, side, s.n, std::min(cap, 2 * s.n),
                    gs(side ? gback : gfront, k));
    }
    prog.add(1);
  });
  DirectSides out;
  out.e.resize(n), out.e_back.resize(n), out.se.resize(n), out.se_back.resize(n);
  out.samples.resize(n), out.samples_back.resize(n);
  for (size_t k = 0; k < n; ++k) {
    out.e[k] = mean(front[k]), out.se[k] = stderr_of(front[k]), out.samples[k] = front[k].n;
    out.e_back[k] = mean(back[k]), out.se_back[k] = stderr_of(back[k]), out.samples_back[k] = back[k].n;
  }
  if (directions_) {
    out.dir.resize(n), out.dir_back.resize(n);
    for (size_t k = 0; k < n; ++k)
      for (int side = 0; side < 2; ++side) {
        const Side& s = side ? back[k] : front[k];
        DirSums& d = side ? out.dir_back[k] : out.dir[k];
        for (size_t a = 0; a < 3; ++a)
          for (size_t c = 0; c < 3; ++c) d.m[a][c] = s.n ? s.dir[a][c] / double(s.n) : 0.0;
      }
  }
  if (!ng) return out;
  // Each group's mean, and the side's error scaled by the root of the group's share of the samples'
  // variance: one group that holds all the light has the side's error.
  out.groups = ng;
  for (auto* q : {&out.group_e, &out.group_e_back, &out.group_se, &out.group_se_back}) q->assign(n * ng, {0, 0, 0});
  for (size_t k = 0; k < n; ++k)
    for (int side = 0; side < 2; ++side) {
      const Side& s = side ? back[k] : front[k];
      if (!s.n) continue;
      const double* a = (side ? gback : gfront).data() + k * gw;
      const std::array<double, 3> mu = side ? out.e_back[k] : out.e[k], se = side ? out.se_back[k] : out.se[k];
      const double ns = double(s.n);
      for (size_t g = 0; g < ng; ++g)
        for (size_t c = 0; c < 3; ++c) {
          const double mg = a[6 * g + c] / ns;
          const double var_g = std::max(0.0, a[6 * g + 3 + c] / ns - mg * mg);
          const double var = std::max(0.0, a[6 * ng + c] / ns - mu[c] * mu[c]);
          (side ? out.group_e_back : out.group_e)[k * ng + g][c] = mg;
          // Groups pulling against each other can leave the total no spread: then the group's own.
          (side ? out.group_se_back : out.group_se)[k * ng + g][c] =
              var > 0 ? se[c] * std::sqrt(var_g / var) : std::sqrt(var_g / ns);
        }
    }
  return out;
}

}  // namespace tpde
