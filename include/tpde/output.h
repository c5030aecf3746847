// Writing a solution: the PLY mesh (positions, normals, irradiance, radiosity, display colours)
// and PNG renders. Every file is written to a temporary beside its target and renamed into place
// only when complete.
#pragma once
#include <array>
#include <optional>
#include <string>

#include "scene.h"
#include "solution.h"

namespace tpde {

void write_ply(const std::string& path, const Scene& scene, const Solution& sol, bool ascii);

// Parses "ex,ey,ez;tx,ty,tz;ux,uy,uz;fov"; throws OptionError("camera", ...).
Camera parse_camera(const std::string& text);
// The scene's own camera (its `# tpde-camera` comment), else one framing the bounding sphere.
Camera default_camera(const Scene& scene);

struct RenderOptions {
  int width = 640, height = 480;
  double exposure = 0;  // multiplies radiance B/pi; 0: automatic
  std::optional<Camera> camera;
  bool progress = false;
  bool irradiance = false;  // show E/pi instead of B/pi (black surfaces stay visible)
  // What rays that leave the scene see: the sky's radiance above the horizon of `up` (as
  // Options::sky), black below it and without a sky.
  std::array<float, 3> sky{0.f, 0.f, 0.f};
  std::array<float, 3> up{0.f, 1.f, 0.f};
};

// Renders and writes `path` atomically. Returns the exposure used.
double render_png(const std::string& path, const Scene& scene, const Solution& sol, const RenderOptions& o);

}  // namespace tpde
