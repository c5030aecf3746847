// The reference path tracer (path_tracer.h).
#include "reference/path_tracer.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "common/progress.h"
#include "common/vec.h"
#include "scene/texture.h"

namespace tpde {
namespace {

constexpr int kMaxDepth = 256;

double lum(const std::array<float, 3>& c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

// An orthonormal pair (u, v) with n (Frisvad's, made robust by Duff et al. 2017).
void basis(float3 n, float3& u, float3& v) {
  const float s = std::copysign(1.f, n.z), a = -1.f / (s + n.z), b = n.x * n.y * a;
  u = float3{1.f + s * n.x * n.x * a, s * b, -s * n.x};
  v = float3{b, s + n.y * n.y * a, -n.y};
}

float3 cosine_sample(float3 n, float r1, float r2) {
  float3 u, v;
  basis(n, u, v);
  const float phi = 2.f * float(M_PI) * r1, sr = std::sqrt(r2);
  return normalize(u * (sr * std::cos(phi)) + v * (sr * std::sin(phi)) + n * std::sqrt(std::max(0.f, 1.f - r2)));
}

// A direction uniform in the cone of half-angle acos(cos_max) about unit axis a.
float3 cone_sample(float3 a, float cos_max, float r1, float r2) {
  float3 u, v;
  basis(a, u, v);
  const float c = 1.f - r1 * (1.f - cos_max), s = std::sqrt(std::max(0.f, 1.f - c * c));
  const float phi = 2.f * float(M_PI) * r2;
  return normalize(u * (s * std::cos(phi)) + v * (s * std::sin(phi)) + a * c);
}

double power_heuristic(double a, double b) { return a * a / (a * a + b * b); }

}  // namespace

ReferenceTracer::ReferenceTracer(const Scene& scene, const DistantLights& lights, bool two_sided_emitters)
    : scene_(scene), rtc_(scene), lights_(lights), two_sided_(two_sided_emitters) {
  hair_ = 1e-5f * std::max(scene.radius, 1e-30f);
  fn_ = scene.face_normals();
  emit_prob_.assign(scene.triangles.size(), 0.0);
  for (const Material& m : scene.materials) glass_ = glass_ || m.transmits();
  for (uint32_t t = 0; t < scene.triangles.size(); ++t) {
    const Material& m = scene.materials[scene.triangles[t].material];
    const double power = lum(m.ke) * double(scene.area(t)) * (two_sided_ ? 2.0 : 1.0);
    if (!m.emits() || !(power > 0)) continue;
    emit_total_ += power;
    emitters_.push_back(t);
    emit_cdf_.push_back(emit_total_);
  }
  for (size_t k = 0; k < emitters_.size(); ++k)
    emit_prob_[emitters_[k]] = (emit_cdf_[k] - (k ? emit_cdf_[k - 1] : 0.0)) / emit_total_;
  cos_sun_ = std::cos(lights_.sun_half_angle);
}

ReferenceTracer::Hit ReferenceTracer::intersect(float3 o, float3 d, float tfar) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z;
  rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
  rh.ray.tnear = 0.f, rh.ray.tfar = tfar, rh.ray.mask = 0xFFFFFFFFu, rh.ray.flags = 0, rh.ray.time = 0.f;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(rtc_.get(), &ctx, &rh);
  Hit h;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
  h.found = true;
  h.tri = rh.hit.primID;
  h.t = rh.ray.tfar, h.u = rh.hit.u, h.v = rh.hit.v;
  return h;
}

std::array<float, 3> ReferenceTracer::transmittance(float3 o, float3 d, float tfar) const {
  if (!glass_) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r{};
    r.org_x = o.x, r.org_y = o.y, r.org_z = o.z;
    r.dir_x = d.x, r.dir_y = d.y, r.dir_z = d.z;
    r.tnear = 0.f, r.tfar = tfar, r.mask = 0xFFFFFFFFu, r.flags = 0, r.time = 0.f;
    rtcOccluded1(rtc_.get(), &ctx, &r);
    const float pass = r.tfar == -INFINITY ? 0.f : 1.f;
    return {pass, pass, pass};
  }
  std::array<float, 3> tr{1.f, 1.f, 1.f};
  for (int layer = 0; layer < 64; ++layer) {
    const Hit h = intersect(o, d, tfar);
    if (!h.found) return tr;
    const Material& m = scene_.materials[scene_.triangles[h.tri].material];
    if (!m.transmits()) return {0.f, 0.f, 0.f};
    for (int c = 0; c < 3; ++c) tr[size_t(c)] *= m.transmit[size_t(c)];
    const float past = hair_ / std::max(std::fabs(dot(fn_[h.tri], d)), 1e-3f);  // a hair behind the pane's plane
    o = o + d * (h.t + past);
    tfar -= h.t + past;
    if (!(tfar > 0.f)) return tr;
  }
  return {0.f, 0.f, 0.f};
}

std::array<float, 3> ReferenceTracer::reflectance(uint32_t tri, float u, float v) const {
  const Triangle& T = scene_.triangles[tri];
  const Material& m = scene_.materials[T.material];
  if (m.kd_map < 0) return m.reflectance();
  float2 uv[3];
  for (int k = 0; k < 3; ++k) uv[k] = T.t[size_t(k)] >= 0 ? scene_.texcoords[size_t(T.t[size_t(k)])] : float2{0.f, 0.f};
  const float w = 1.f - u - v;
  const std::array<float, 3> x =
      sample_texture(scene_.textures[size_t(m.kd_map)], w * uv[0].x + u * uv[1].x + v * uv[2].x,
                     w * uv[0].y + u * uv[1].y + v * uv[2].y);
  return {(1.f - m.transmit[0]) * x[0], (1.f - m.transmit[1]) * x[1], (1.f - m.transmit[2]) * x[2]};
}

double ReferenceTracer::light_pdf(uint32_t tri, float d, float cos_y) const {
  const double p = emit_prob_[tri];
  if (!(p > 0) || !(cos_y > 0)) return 0;
  return p / double(scene_.area(tri)) * double(d) * double(d) / double(cos_y);
}

std::array<double, 3> ReferenceTracer::direct(float3 x, float3 n, Rng& rng) const {
  std::array<double, 3> e{0, 0, 0};
  const float3 o = x + n * hair_;
  if (!emitters_.empty()) {
    const double pick = double(rng.next_u64() >> 11) * 0x1.0p-53 * emit_total_;
    const size_t k = std::min(emitters_.size() - 1,
                              size_t(std::upper_bound(emit_cdf_.begin(), emit_cdf_.end(), pick) - emit_cdf_.begin()));
    const uint32_t tri = emitters_[k];
    const Triangle& T = scene_.triangles[tri];
    float a = rng.next_float(), b = rng.next_float();
    if (a + b > 1.f) a = 1.f - a, b = 1.f - b;
    const float3 p0 = scene_.positions[T.v[0]], p1 = scene_.positions[T.v[1]], p2 = scene_.positions[T.v[2]];
    const float3 y = p0 + (p1 - p0) * a + (p2 - p0) * b;
    const float3 dv = y - o;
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
          const double weight = power_heuristic(pl, pb) * double(cx) / pl;
          const std::array<float, 3>& ke = scene_.materials[T.material].ke;
          for (int c = 0; c < 3; ++c) e[size_t(c)] += weight * double(ke[size_t(c)]) * double(tr[size_t(c)]);
        }
      }
    }
  }
  if (lights_.sun) {
    const float3 w = cone_sample(lights_.sun_dir, cos_sun_, rng.next_float(), rng.next_float());
    const float cx = dot(n, w);
    if (cx > 0.f) {
      const std::array<float, 3> tr = transmittance(o, w, INFINITY);
      // Radiance E / (pi sin^2 a) over the cone (solid angle 2 pi (1 - cos a)), as emitters.cpp.
      const double scale = 2.0 / (1.0 + double(cos_sun_)) * double(cx);
      for (int c = 0; c < 3; ++c)
        e[size_t(c)] += scale * double(lights_.sun_irradiance[size_t(c)]) * double(tr[size_t(c)]);
    }
  }
  return e;
}

std::array<double, 3> ReferenceTracer::sample(float3 x, float3 n, Rng& rng) const {
  std::array<double, 3> e{0, 0, 0}, thr{1, 1, 1};
  for (int depth = 0; depth < kMaxDepth; ++depth) {
    const std::array<double, 3> d = direct(x, n, rng);
    for (int c = 0; c < 3; ++c) e[size_t(c)] += thr[size_t(c)] * d[size_t(c)];
    const float3 w = cosine_sample(n, rng.next_float(), rng.next_float());
    const double pb = double(dot(n, w)) / M_PI;
    float3 o = x + n * hair_;
    float travelled = 0.f;
    Hit h;
    // Straight through thin glass (as the photons: by luminance against reflecting there).
    std::array<float, 3> rho{0.f, 0.f, 0.f};
    for (int layer = 0;; ++layer) {
      h = intersect(o, w, INFINITY);
      if (!h.found || layer == 64) break;
      travelled += h.t;
      const Material& m = scene_.materials[scene_.triangles[h.tri].material];
      // Emission seen along the cosine direction, weighted against the light sample.
      if (m.emits() && emit_prob_[h.tri] > 0) {
        float cy = -dot(fn_[h.tri], w);
        if (two_sided_) cy = std::fabs(cy);
        if (cy > 0.f) {
          const double weight = power_heuristic(pb, light_pdf(h.tri, travelled, cy));
          for (int c = 0; c < 3; ++c) e[size_t(c)] += thr[size_t(c)] * M_PI * double(m.ke[size_t(c)]) * weight;
        }
      }
      rho = reflectance(h.tri, h.u, h.v);
      if (!m.transmits()) break;
      const double pt = lum(m.transmit), pr = lum(rho);
      if (!(pt + pr > 0)) {
        rho = {0.f, 0.f, 0.f};
        break;
      }
      const double q = pt / (pt + pr);
      if (double(rng.next_float()) < q) {
        for (int c = 0; c < 3; ++c) thr[size_t(c)] *= double(m.transmit[size_t(c)]) / q;
        const float past = hair_ / std::max(std::fabs(dot(fn_[h.tri], w)), 1e-3f);
        o = o + w * (h.t + past);
        travelled += past;
        continue;
      }
      for (int c = 0; c < 3; ++c) rho[size_t(c)] = float(double(rho[size_t(c)]) / (1.0 - q));
      break;
    }
    if (!h.found) {
      // Out of the scene: the sky, for directions above its horizon.
      if (dot(w, lights_.up) > 0.f)
        for (int c = 0; c < 3; ++c) e[size_t(c)] += thr[size_t(c)] * M_PI * double(lights_.sky[size_t(c)]);
      break;
    }
    for (int c = 0; c < 3; ++c) thr[size_t(c)] *= double(rho[size_t(c)]);
    if (!(thr[0] > 0 || thr[1] > 0 || thr[2] > 0)) break;
    if (depth >= 3) {
      const double q = std::min(1.0, std::max({thr[0], thr[1], thr[2]}));
      if (!(double(rng.next_float()) < q)) break;
      for (double& c : thr) c /= q;
    }
    float3 fn = fn_[h.tri];
    if (dot(fn, w) > 0.f) fn = fn * -1.f;  // reflect on the side the path arrives from
    x = o + w * h.t;
    n = fn;
  }
  return e;
}

std::vector<ReferenceValue> ReferenceTracer::irradiance(const std::vector<ReferencePoint>& points, uint64_t paths,
                                                        uint64_t seed, Progress* progress) const {
  std::vector<ReferenceValue> out(points.size());
  const uint64_t n = std::max<uint64_t>(paths, 1);
  tbb::parallel_for(size_t(0), points.size(), [&](size_t i) {
    Rng rng(seed, uint64_t(i));
    std::array<double, 3> sum{0, 0, 0}, sq{0, 0, 0};
    for (uint64_t k = 0; k < n; ++k) {
      const std::array<double, 3> s = sample(points[i].pos, points[i].normal, rng);
      for (int c = 0; c < 3; ++c) sum[size_t(c)] += s[size_t(c)], sq[size_t(c)] += s[size_t(c)] * s[size_t(c)];
    }
    for (int c = 0; c < 3; ++c) {
      const double mean = sum[size_t(c)] / double(n);
      out[i].e[size_t(c)] = mean;
      const double var = n > 1 ? std::max(0.0, (sq[size_t(c)] - double(n) * mean * mean) / double(n - 1)) : 0.0;
      out[i].se[size_t(c)] = std::sqrt(var / double(n));
    }
    if (progress) progress->add(1);
  });
  return out;
}

}  // namespace tpde
