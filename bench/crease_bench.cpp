// tpde-bench-crease: the crease bias on a real scene against an independent reference. Solves the
// scene once (one seed: the plain and the fitted estimates come from the same crossings), then
// path-traces the irradiance at every vertex whose disc the crease correction clipped, and prints
// per category the mean relative error of the plain estimate (the mean over the free region) and
// of the local-linear fit (moment_fit.h), the RMS relative error of each, and each one's noise:
// the RMS difference between two seeds, / sqrt(2), relative to the reference (photon noise alone,
// whatever the reference's own error).
//
// The reference is a plain path tracer written here on Embree, sharing nothing with tpde but the
// loaded scene: E(x) = direct + indirect, direct by sampling the emitters' area (one-sided along
// their counter-clockwise normal), indirect by a cosine-weighted direction and, at the hit y,
// rho(y) E(y) estimated the same way (Russian roulette by rho after 3 bounces; both sides of every
// surface reflect, as in tpde). Paths start a hair off the vertex along its normal and into its
// own triangles, so that a vertex on a crease does not see past the other surface.
#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include <tpde/load.h>
#include <tpde/solution.h>

#include "common/rng.h"
#include "common/vec.h"

using namespace tpde;

namespace {

double lum(const std::array<double, 3>& c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

class PathTracer {
 public:
  explicit PathTracer(const Scene& s) : s_(s) {
    dev_ = rtcNewDevice(nullptr);
    rs_ = rtcNewScene(dev_);
    RTCGeometry g = rtcNewGeometry(dev_, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), s.positions.size() + 1));
    for (size_t i = 0; i < s.positions.size(); ++i)
      vb[3 * i] = s.positions[i].x, vb[3 * i + 1] = s.positions[i].y, vb[3 * i + 2] = s.positions[i].z;
    auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(uint32_t), s.triangles.size()));
    for (size_t i = 0; i < s.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) ib[3 * i + k] = s.triangles[i].v[k];
    rtcCommitGeometry(g);
    rtcAttachGeometry(rs_, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(rs_);
    fn_ = s.face_normals();
    for (uint32_t t = 0; t < s.triangles.size(); ++t)
      if (s.materials[s.triangles[t].material].emits() && s.area(t) > 0) {
        emit_area_ += s.area(t);
        emitters_.push_back(t);
        emit_cdf_.push_back(emit_area_);
      }
    hair_ = 1e-5f * s.radius;
  }
  ~PathTracer() {
    rtcReleaseScene(rs_);
    rtcReleaseDevice(dev_);
  }

  // One sample of E at x (normal n, a point already off the surface).
  std::array<double, 3> sample(float3 x, float3 n, Rng& rng) const {
    std::array<double, 3> e{0, 0, 0}, thr{1, 1, 1};
    for (int depth = 0; depth < 256; ++depth) {
      const std::array<double, 3> d = direct(x, n, rng);
      for (int c = 0; c < 3; ++c) e[c] += thr[c] * d[c];
      // Indirect: E_ind = pi * L_in, L_in = rho(y) E(y) / pi, with a cosine-weighted direction.
      float3 u, v;
      basis(n, u, v);
      const float r1 = rng.next_float(), r2 = rng.next_float();
      const float phi = 2 * float(M_PI) * r1, sr = std::sqrt(r2);
      const float3 w = normalize(u * (sr * std::cos(phi)) + v * (sr * std::sin(phi)) + n * std::sqrt(1 - r2));
      uint32_t tri;
      float t;
      if (!hit(x, w, 1e30f, tri, t)) break;
      const Material& m = s_.materials[s_.triangles[tri].material];
      const std::array<float, 3> rho = m.reflectance();
      for (int c = 0; c < 3; ++c) thr[c] *= rho[c];
      if (depth >= 3) {  // Russian roulette by the path's reflectance
        const double q = std::min(1.0, std::max({thr[0], thr[1], thr[2]}));
        if (!(rng.next_float() < q)) break;
        for (double& c : thr) c /= q;
      }
      float3 fn = fn_[tri];
      if (dot(fn, w) > 0) fn = fn * -1.f;  // the side the path arrives on
      x = x + w * t + fn * hair_;
      n = fn;
    }
    return e;
  }

 private:
  static void basis(float3 n, float3& u, float3& v) {
    const float3 a = std::fabs(n.x) > 0.5f ? float3{0, 1, 0} : float3{1, 0, 0};
    u = normalize(cross(a, n));
    v = cross(n, u);
  }

  bool hit(float3 o, float3 d, float tfar, uint32_t& tri, float& t) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh{};
    rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z;
    rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
    rh.ray.tnear = 0.f, rh.ray.tfar = tfar, rh.ray.mask = 0xFFFFFFFF, rh.ray.flags = 0, rh.ray.time = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(rs_, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    tri = rh.hit.primID;
    t = rh.ray.tfar;
    return true;
  }

  // Direct irradiance from one point on the emitters (chosen by area).
  std::array<double, 3> direct(float3 x, float3 n, Rng& rng) const {
    if (emitters_.empty()) return {0, 0, 0};
    const double pick = double(rng.next_float()) * emit_area_;
    const size_t k = std::min(emitters_.size() - 1,
                              size_t(std::upper_bound(emit_cdf_.begin(), emit_cdf_.end(), pick) - emit_cdf_.begin()));
    const Triangle& tr = s_.triangles[emitters_[k]];
    float a = rng.next_float(), b = rng.next_float();
    if (a + b > 1) a = 1 - a, b = 1 - b;
    const float3 p0 = s_.positions[tr.v[0]], p1 = s_.positions[tr.v[1]], p2 = s_.positions[tr.v[2]];
    const float3 y = p0 + (p1 - p0) * a + (p2 - p0) * b;
    const float3 dv = y - x;
    const float d2 = dot(dv, dv), d = std::sqrt(d2);
    const float3 w = dv * (1.f / d);
    const float cx = dot(n, w), cy = -dot(fn_[emitters_[k]], w);
    if (!(cx > 0) || !(cy > 0)) return {0, 0, 0};
    uint32_t tri;
    float t;
    if (hit(x, w, d * (1 - 1e-4f), tri, t)) return {0, 0, 0};
    const std::array<float, 3>& ke = s_.materials[tr.material].ke;
    const double g = double(cx) * cy * emit_area_ / d2;
    return {ke[0] * g, ke[1] * g, ke[2] * g};
  }

  const Scene& s_;
  RTCDevice dev_;
  RTCScene rs_;
  std::vector<float3> fn_;
  std::vector<uint32_t> emitters_;
  std::vector<double> emit_cdf_;
  double emit_area_ = 0;
  float hair_;
};

// Per vertex, the unit direction from it into its own triangles in its tangent plane.
std::vector<float3> inward(const SampleMesh& m) {
  std::vector<float3> in(m.size(), float3{0, 0, 0});
  for (const auto& t : m.tris) {
    const float3 c = (m.pos[t[0]] + m.pos[t[1]] + m.pos[t[2]]) * (1.f / 3.f);
    for (uint32_t v : t) in[v] = in[v] + normalize(c - m.pos[v]);
  }
  for (size_t v = 0; v < m.size(); ++v) {
    const float3 d = in[v] - m.nrm[v] * dot(in[v], m.nrm[v]);
    in[v] = length(d) > 1e-3f ? normalize(d) : float3{0, 0, 0};
  }
  return in;
}

struct Acc {
  int n = 0;
  double plain = 0, fit = 0, plain2 = 0, fit2 = 0, ref_var = 0;
  double noise_plain = 0, noise_fit = 0;  // squared seed-to-seed differences / 2, relative
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Crease bias of tpde against a path-traced reference at the clipped vertices"};
  std::string scene = "../shared/scenes/cornell-box-original/CornellBox-Original.obj";
  uint64_t photons = 1000000, paths = 4096, seed = 1;
  double radius = 0.04, max_edge = 0.06;
  app.add_option("--scene", scene)->capture_default_str();
  app.add_option("--photons", photons)->capture_default_str();
  app.add_option("--radius", radius)->capture_default_str();
  app.add_option("--max-edge", max_edge)->capture_default_str();
  app.add_option("--paths", paths, "reference paths per vertex")->capture_default_str();
  app.add_option("--seed", seed)->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  LoadResult lr = load_obj(scene);
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.photons = photons;
  o.radius = radius;
  o.max_edge = max_edge;
  o.seed = seed;
  const Solution fit = solve(lr.scene, o);
  o.moment_fit = false;
  const Solution plain = solve(lr.scene, o);
  o.seed = seed + 1;
  const Solution plain2 = solve(lr.scene, o);
  o.moment_fit = true;
  const Solution fit2 = solve(lr.scene, o);
  const SampleMesh& m = fit.mesh;
  const float whole = float(M_PI) * float(radius) * float(radius);
  std::vector<size_t> crease;
  for (size_t v = 0; v < m.size(); ++v)
    if (fit.disc_area[v] < 0.99f * whole && !lr.scene.materials[m.material[v]].emits()) crease.push_back(v);
  std::fprintf(stderr, "%zu vertices, %zu clipped; tpde %.1f s per solve; path tracing %llu paths each\n", m.size(),
               crease.size(), fit.stats.total_seconds, (unsigned long long)paths);

  PathTracer pt(lr.scene);
  const std::vector<float3> in = inward(m);
  std::vector<double> ref(crease.size()), ref_var(crease.size());
  tbb::parallel_for(size_t(0), crease.size(), [&](size_t i) {
    const size_t v = crease[i];
    const float h = 1e-4f * lr.scene.radius;
    const float3 x = m.pos[v] + (m.nrm[v] + in[v]) * h;
    Rng rng(seed + 7, v);
    double s = 0, s2 = 0;
    for (uint64_t k = 0; k < paths; ++k) {
      const double e = lum(pt.sample(x, m.nrm[v], rng));
      s += e, s2 += e * e;
    }
    ref[i] = s / double(paths);
    ref_var[i] = std::max(0.0, s2 / double(paths) - ref[i] * ref[i]) / double(paths);
  });

  // Categories: the room's surfaces; the boxes' sides where they meet the floor, lit and the dark
  // face (reference under a fifth of the category's median); other clipped vertices of the boxes.
  std::map<std::string, Acc> acc;
  std::vector<double> box_ref;
  for (size_t i = 0; i < crease.size(); ++i) {
    const size_t v = crease[i];
    const std::string& mesh = lr.scene.meshes[m.mesh[v]].name;
    if (mesh.find("Box") != std::string::npos && std::fabs(m.nrm[v].y) < 0.1f) box_ref.push_back(ref[i]);
  }
  std::sort(box_ref.begin(), box_ref.end());
  const double box_median = box_ref.empty() ? 0 : box_ref[box_ref.size() / 2];
  const float floor_y = -float(lr.scene.offset[1]);  // the floor of the McGuire boxes is at y = 0
  for (size_t i = 0; i < crease.size(); ++i) {
    const size_t v = crease[i];
    const std::string& mesh = lr.scene.meshes[m.mesh[v]].name;
    std::string cat;
    if (mesh.find("Box") != std::string::npos) {
      if (std::fabs(m.nrm[v].y) < 0.1f && m.pos[v].y < floor_y + 1e-3f)
        cat = ref[i] < 0.2 * box_median ? "box sides at the floor, dark face" : "box sides at the floor, lit";
      else
        cat = "boxes, other creases";
    } else {
      cat = mesh == "floor" || mesh == "ceiling" ? mesh : "walls";
    }
    if (!(ref[i] > 0)) continue;
    const double ep = lum(plain.irradiance[v]) / ref[i] - 1, ef = lum(fit.irradiance[v]) / ref[i] - 1;
    for (const std::string& c : {cat, std::string(cat.rfind("box", 0) == 0 ? "" : "floor, walls and ceiling")}) {
      if (c.empty()) continue;
      Acc& a = acc[c];
      ++a.n;
      a.plain += ep, a.fit += ef, a.plain2 += ep * ep, a.fit2 += ef * ef;
      a.ref_var += ref_var[i] / (ref[i] * ref[i]);
      const double dp = (lum(plain.irradiance[v]) - lum(plain2.irradiance[v])) / ref[i];
      const double df = (lum(fit.irradiance[v]) - lum(fit2.irradiance[v])) / ref[i];
      a.noise_plain += dp * dp / 2, a.noise_fit += df * df / 2;
    }
  }
  std::printf(
      "| crease vertices | n | plain: mean error | fit: mean error | plain: RMS error | fit: RMS error | "
      "plain: noise | fit: noise | noise fit / plain |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (auto& [name, a] : acc) {
    const double n = a.n;
    const double mp = a.plain / n, mf = a.fit / n;
    const double np = std::sqrt(a.noise_plain / n), nf = std::sqrt(a.noise_fit / n);
    std::printf("| %s | %d | %+.2f%% ± %.2f%% | %+.2f%% ± %.2f%% | %.2f%% | %.2f%% | %.2f%% | %.2f%% | %.2f |\n",
                name.c_str(), a.n, 100 * mp, 100 * std::sqrt(a.plain2 / n - mp * mp) / std::sqrt(n), 100 * mf,
                100 * std::sqrt(a.fit2 / n - mf * mf) / std::sqrt(n), 100 * std::sqrt(a.plain2 / n),
                100 * std::sqrt(a.fit2 / n), 100 * np, 100 * nf, np > 0 ? nf / np : 0.0);
  }
  // The worst disagreements with the reference (either estimator), to see what they are.
  std::vector<std::pair<double, size_t>> worst;
  for (size_t i = 0; i < crease.size(); ++i)
    if (ref[i] > 0) worst.emplace_back(std::fabs(lum(plain.irradiance[crease[i]]) / ref[i] - 1), i);
  std::sort(worst.rbegin(), worst.rend());
  std::printf("\nworst plain errors: vertex (mesh, position, normal): reference, plain, fit, free area / disc\n");
  for (size_t k = 0; k < std::min<size_t>(8, worst.size()); ++k) {
    const size_t i = worst[k].second, v = crease[i];
    const float3 p = m.pos[v] + float3{float(lr.scene.offset[0]), float(lr.scene.offset[1]), float(lr.scene.offset[2])};
    std::printf("  %s (%.3f %.3f %.3f) n (%.2f %.2f %.2f): %.4g, %.4g, %.4g, %.3f\n",
                lr.scene.meshes[m.mesh[v]].name.c_str(), p.x, p.y, p.z, m.nrm[v].x, m.nrm[v].y, m.nrm[v].z, ref[i],
                lum(plain.irradiance[v]), lum(fit.irradiance[v]), fit.disc_area[v] / whole);
  }
  const Acc& room = acc["floor, walls and ceiling"];
  std::printf(
      "\nreference: %llu paths per vertex; its relative standard error, RMS over the room's crease vertices: "
      "%.2f%%\n",
      (unsigned long long)paths, room.n ? 100 * std::sqrt(room.ref_var / room.n) : 0.0);
  return 0;
}
