// Cameras for the renders: the --camera text form and the default view of a scene.
#include <cmath>
#include <string>
#include <sstream>

#include <tpde/options.h>
#include <tpde/output.h>

#include "common/vec.h"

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
  if (!(c.fov_degrees > 0 && c.fov_degrees < 180)) throw OptionError("camera", "the field of view must lie between 0 and 180 degrees");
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

Camera default_camera(const Scene& s) {
  if (s.camera) return *s.camera;
  // Frame the bounding sphere from above a front diagonal, a little wider than needed.
  const float3 off{float(s.offset[0]), float(s.offset[1]), float(s.offset[2])};
  Camera c;
  c.fov_degrees = 40.f;
  c.target = off;
  float3 dir = normalize(float3{0.55f, 0.45f, 0.7f});
  c.eye = off + dir * (1.1f * s.radius / std::sin(0.5f * c.fov_degrees * float(M_PI) / 180.f));
  c.up = {0, 1, 0};
  return c;
}

}  // namespace tpde
