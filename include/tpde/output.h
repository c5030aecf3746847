// Writing a solution: the PLY mesh (positions, normals, irradiance, radiosity, display colours)
// and PNG renders. The path forms write to a temporary beside the target and rename it into place
// only when complete; the stream forms let a caller commit several outputs together.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "scene.h"
#include "solution.h"

namespace tpde {

// Throws std::runtime_error, before writing anything, when a value does not fit the PLY's floats.
void write_ply(std::ostream& out, const Scene& scene, const Solution& sol, bool ascii);
void write_ply(const std::string& path, const Scene& scene, const Solution& sol, bool ascii);

// Parses "ex,ey,ez;tx,ty,tz;ux,uy,uz;fov"; throws OptionError("camera", ...).
Camera parse_camera(const std::string& text);
// Throws OptionError("camera", ...) unless the camera's rays can be traced in this scene: eye and
// target within 1e18 of the scene's centre (Embree refuses rays from beyond 1.8e18), a view
// direction and an up vector that are not parallel.
void check_camera(const Scene& scene, const Camera& camera);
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

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // sRGB, row-major from the top
  double exposure = 0;       // the exposure used
};

// Renders the solution (throws OptionError for a size out of range or an unusable camera).
Image render_image(const Scene& scene, const Solution& sol, const RenderOptions& o);
void write_png(std::ostream& out, const Image& image);
// Renders and writes `path` atomically. Returns the exposure used.
double render_png(const std::string& path, const Scene& scene, const Solution& sol, const RenderOptions& o);

}  // namespace tpde
