// PNG renders of a solution: Embree primary rays against the sample mesh, outgoing radiance
// B/pi interpolated from the vertices with barycentric weights, an exposure (automatic or given)
// and sRGB encoding through libpng. Back faces show black: radiosity is one-sided.
#pragma once
#include <optional>
#include <string>

#include "pipeline.h"

namespace tpde {

struct Camera {
  float3 eye, target, up;
  float fov_degrees;  // vertical
};

// Parses "ex,ey,ez;tx,ty,tz;ux,uy,uz;fov"; throws std::invalid_argument.
Camera parse_camera(const std::string& text);
// The camera the scene file names (a "# tpde-camera eye ... target ... up ... fov F" comment,
// as tpde-scene writes for the Cornell box), else one framing the bounding sphere.
Camera default_camera(const Scene& scene);

struct RenderOptions {
  int width = 640, height = 480;
  double exposure = 0;  // multiplies radiance B/pi; 0: automatic
  std::optional<Camera> camera;
  bool progress = false;
  bool irradiance = false;  // show E/pi instead of B/pi (black surfaces stay visible)
};

// Renders and writes `path` atomically. Returns the exposure used.
double render_png(const std::string& path, const Scene& scene, const Solution& sol, const RenderOptions& o);

}  // namespace tpde
