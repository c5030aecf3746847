// Cameras for the renders: the --camera text form (read and written) and the default view of a
// scene: from inside when the scene encloses its centre, else from outside.
#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <tpde/options.h>
#include <tpde/output.h>

#include "common/vec.h"
#include "trace/embree_ray.h"
#include "trace/embree_scene.h"

namespace tpde {
namespace {

float3 parse3(const std::string& s) {
  float3 v;
  char c1, c2, rest;
  std::istringstream in(s);
  if (!(in >> v.x >> c1 >> v.y >> c2 >> v.z) || c1 != ',' || c2 != ',' || (in >> rest))
    throw OptionError("camera", "expected x,y,z, got '" + s + "'");
  if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
    throw OptionError("camera", "coordinates must be finite, got '" + s + "'");
  return v;
}

// A world point relative to the scene's centre, subtracted in double precision.
float3 camera_relative(const Scene& s, const float3& p) {
  return float3{float(double(p.x) - s.offset[0]), float(double(p.y) - s.offset[1]), float(double(p.z) - s.offset[2])};
}

}  // namespace

Camera parse_camera(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  std::string p;
  while (std::getline(ss, p, ';')) parts.push_back(p);
  if (parts.size() != 4) throw OptionError("camera", "expected \"eye;target;up;fov\", got '" + text + "'");
  Camera c{parse3(parts[0]), parse3(parts[1]), parse3(parts[2]), 0.f};
  std::istringstream f(parts[3]);
  char rest;
  if (!(f >> c.fov_degrees) || (f >> rest)) throw OptionError("camera", "bad field of view '" + parts[3] + "'");
  if (!(c.fov_degrees > 0 && c.fov_degrees < 180))
    throw OptionError("camera", "the field of view must lie between 0 and 180 degrees");
  if (length(cross(c.target - c.eye, c.up)) == 0.f) throw OptionError("camera", "up is parallel to the view");
  return c;
}

void check_camera(const Scene& s, const Camera& c) {
  // Embree refuses rays whose origin lies beyond 1.844e18 (its FLT_LARGE); the loader keeps the
  // geometry within 1e17 of the centre (so the default camera, 3.3 bounding radii out, stays within
  // 1e18), and the camera is held to 1e18.
  for (const float3* p : {&c.eye, &c.target}) {
    const double q[3] = {double(p->x) - s.offset[0], double(p->y) - s.offset[1], double(p->z) - s.offset[2]};
    for (double x : q)
      if (!(std::fabs(x) <= 1e18))
        throw OptionError("camera", std::string(p == &c.eye ? "the eye" : "the target") +
                                        " must lie within 1e18 of the scene's centre");
  }
  const float3 fwd = normalize(camera_relative(s, c.target) - camera_relative(s, c.eye));
  if (!(dot(fwd, fwd) > 0.f)) throw OptionError("camera", "the eye and the target coincide");
  if (!(length(cross(fwd, normalize(c.up))) > 1e-6f)) throw OptionError("camera", "up is parallel to the view");
}

namespace {

// The scene's triangles in an Embree scene, for the few rays that place the default camera.
class RayProbe {
 public:
  explicit RayProbe(const Scene& s) : rtc_(s) {}
  // Distance to the first surface from the scene centre along d (unit), or infinity.
  float hit(const float3& d) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh = make_rayhit(float3{0.f, 0.f, 0.f}, d, 0.f, INFINITY);
    rtcIntersect1(rtc_.get(), &ctx, &rh);
    return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? INFINITY : rh.ray.tfar;
  }

 private:
  EmbreeScene rtc_;
};

// Distance from the centre along d to the bounding box of the positions (the centre is inside).
float to_box(const Scene& s, const float3& d) {
  float3 lo{0, 0, 0}, hi{0, 0, 0};
  for (const float3& p : s.positions) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  float t = INFINITY;
  const float dc[3] = {d.x, d.y, d.z}, l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z};
  for (int k = 0; k < 3; ++k)
    if (dc[k] != 0.f) t = std::min(t, (dc[k] > 0 ? h[k] : l[k]) / dc[k]);
  return t;
}

// From inside, when at least 3/4 of the rays from the centre hit a surface: the eye on the
// longest free horizontal axis through the centre (y is up), backed towards the line's end, or
// in an opening behind it (the Cornell box's open front), looking along the line, 60 degrees wide.
std::optional<Camera> interior_camera(const Scene& s) {
  if (s.triangles.empty()) return std::nullopt;
  const RayProbe probe(s);
  constexpr int kRays = 1024;
  int open = 0;
  for (int i = 0; i < kRays; ++i) {  // a Fibonacci spiral, as the tracer's leak test
    const float z = 1.f - (2.f * float(i) + 1.f) / float(kRays), rho = std::sqrt(std::max(0.f, 1.f - z * z));
    const float phi = float(i) * 2.39996323f;
    open += std::isinf(probe.hit(float3{rho * std::cos(phi), rho * std::sin(phi), z}));
  }
  if (open * 4 > kRays) return std::nullopt;
  // Along the horizontal axes only: rooms are mostly built along them, and a view square to the
  // walls reads best.
  float best = -1.f, best_back = 0.f;
  bool best_open = false;  // an opening behind the eye
  float3 best_dir{0, 0, 1};
  for (const float3 d : {float3{1, 0, 0}, float3{-1, 0, 0}, float3{0, 0, 1}, float3{0, 0, -1}}) {
    const float ahead = std::min(probe.hit(d), to_box(s, d)), behind = probe.hit(d * -1.f);
    // An opening behind wins (the eye then stands in it, on the bounding box); else the longest line.
    const float back = std::isinf(behind) ? to_box(s, d * -1.f) : 0.9f * behind;
    const float score = ahead + back + (std::isinf(behind) ? 4.f * s.radius : 0.f);
    if (score > best) best = score, best_back = back, best_dir = d, best_open = std::isinf(behind);
  }
  const float3 off{float(s.offset[0]), float(s.offset[1]), float(s.offset[2])};
  Camera c;
  c.fov_degrees = 60.f;
  float back = best_back;
  if (best_open) {
    // In an opening (a box open at the front): step back out of it until the box's cross-section
    // fits the view (4:3), as the Cornell box's own camera stands, the floor and the light in sight.
    const float3 side{best_dir.z, 0.f, -best_dir.x};
    const float half_h = std::max(to_box(s, float3{0, 1, 0}), to_box(s, float3{0, -1, 0}));
    const float half_w = std::max(to_box(s, side), to_box(s, side * -1.f));
    const float t = std::tan(0.5f * c.fov_degrees * float(M_PI) / 180.f);
    back += std::max(half_h / t, half_w / (t * 4.f / 3.f));
  }
  c.eye = off + best_dir * -back;
  c.target = off + best_dir * std::max(s.radius, 1e-30f);
  c.up = {0, 1, 0};
  return c;
}

// The part of the scene an outside view frames: every mesh but the emitters and those that span
// most of the scene (a backdrop, a ground plane: the Mori knob's curved sheet and its light panel),
// as a bounding sphere (centre relative to the scene's, radius); all of it where too little is left.
std::pair<float3, float> subject_sphere(const Scene& s) {
  std::vector<float3> lo(s.meshes.size(), float3{INFINITY, INFINITY, INFINITY}),
      hi(s.meshes.size(), float3{-INFINITY, -INFINITY, -INFINITY});
  for (size_t k = 0; k < s.meshes.size(); ++k)
    for (uint32_t t = s.meshes[k].first_tri; t < s.meshes[k].first_tri + s.meshes[k].tri_count; ++t)
      for (uint32_t v : s.triangles[t].v) {
        const float3 p = s.positions[v];
        lo[k] = {std::min(lo[k].x, p.x), std::min(lo[k].y, p.y), std::min(lo[k].z, p.z)};
        hi[k] = {std::max(hi[k].x, p.x), std::max(hi[k].y, p.y), std::max(hi[k].z, p.z)};
      }
  float3 a{INFINITY, INFINITY, INFINITY}, b{-INFINITY, -INFINITY, -INFINITY};
  for (size_t k = 0; k < s.meshes.size(); ++k) {
    const Mesh& m = s.meshes[k];
    if (!(lo[k].x <= hi[k].x) || length(hi[k] - lo[k]) > s.radius) continue;  // spans most of the scene
    if (m.tri_count && s.materials[s.triangles[m.first_tri].material].emits()) continue;
    a = {std::min(a.x, lo[k].x), std::min(a.y, lo[k].y), std::min(a.z, lo[k].z)};
    b = {std::max(b.x, hi[k].x), std::max(b.y, hi[k].y), std::max(b.z, hi[k].z)};
  }
  if (!(a.x <= b.x) || length(b - a) < 0.05f * s.radius) return {float3{0, 0, 0}, s.radius};
  return {(a + b) * 0.5f, 0.5f * length(b - a)};
}

}  // namespace

Camera default_camera(const Scene& s) {
  if (s.camera) return *s.camera;
  if (const auto inside = interior_camera(s)) return *inside;
  // Frame the subject's bounding sphere from above a front diagonal, a little wider than needed.
  const float3 off{float(s.offset[0]), float(s.offset[1]), float(s.offset[2])};
  const auto [centre, radius] = subject_sphere(s);
  Camera c;
  c.fov_degrees = 40.f;
  c.target = off + centre;
  float3 dir = normalize(float3{0.55f, 0.45f, 0.7f});
  c.eye = c.target + dir * (1.1f * radius / std::sin(0.5f * c.fov_degrees * float(M_PI) / 180.f));
  c.up = {0, 1, 0};
  return c;
}

std::string format_camera(const Camera& c) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g;%.9g,%.9g,%.9g;%.9g,%.9g,%.9g;%.9g", c.eye.x, c.eye.y, c.eye.z,
                c.target.x, c.target.y, c.target.z, c.up.x, c.up.y, c.up.z, c.fov_degrees);
  return buf;
}

}  // namespace tpde
