// Writing a solution: the PLY or glTF mesh (positions, normals, irradiance, radiosity, display
// colours) and PNG or OpenEXR renders. The path forms write to a temporary beside the target and rename it into place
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

// The automatic exposure: the multiplier of radiance B/pi (E/pi with `irradiance`) that maps the
// 95th percentile, by surface area, of the lit side of the non-emitting vertices to 1.
double auto_exposure(const Scene& scene, const Solution& sol, bool irradiance = false);

// What a re-render needs to draw a result as the solve's image drew it, kept in the result file:
// the camera (unset: the scene's own, if it has one) and the image's exposure (0: none rendered).
struct ResultView {
  std::optional<Camera> camera;
  double image_exposure = 0;
};

// Throws std::runtime_error, before writing anything, when a value does not fit the PLY's floats.
// The vertex colours are the lit side's radiance B/pi times `exposure` (0: auto_exposure), sRGB.
// Where some vertex's material is thin glass, each vertex's transmittance is written too.
void write_ply(std::ostream& out, const Scene& scene, const Solution& sol, bool ascii, double exposure = 0,
               const ResultView& view = {});
void write_ply(const std::string& path, const Scene& scene, const Solution& sol, bool ascii, double exposure = 0,
               const ResultView& view = {});

// glTF 2.0 (binary .glb, or .gltf with the buffer embedded as a data URI): one triangle mesh with
// POSITION, NORMAL, COLOR_0 (the lit side's radiance B/pi times `exposure`, 0: auto_exposure,
// linear as glTF defines its colours, clamped to [0, 1]) and the custom attributes _IRRADIANCE,
// _RADIOSITY, _BACK_IRRADIANCE and _BACK_RADIOSITY (W/m^2 per channel, float VEC3; the back ones
// only where some vertex has a back side; _TRANSMITTANCE where some vertex is thin glass). Same
// range check as write_ply.
void write_gltf(std::ostream& out, const Scene& scene, const Solution& sol, bool binary, double exposure = 0,
                const ResultView& view = {});

// A result written by write_ply or write_gltf, read back for re-rendering: a scene of one mesh
// with a non-emitting material per transmittance (opaque, or each thin glass the file holds), the
// solution of its vertices (irradiance and radiosity, both sides), the exposure its colours were
// made with and its view (the camera as Scene::camera; 0 where the file has none). Textures are not
// in the file: a re-render shows each vertex's radiosity.
struct SavedResult {
  Scene scene;
  Solution solution;
  double exposure = 0;        // of the vertex colours
  double image_exposure = 0;  // of the solve's image
};
// By extension: .glb and .gltf as write_gltf writes them, anything else as PLY. Throws InputError.
SavedResult read_result(const std::string& path);

// Parses "ex,ey,ez;tx,ty,tz;ux,uy,uz;fov"; throws OptionError("camera", ...).
Camera parse_camera(const std::string& text);
// Throws OptionError("camera", ...) unless the camera's rays can be traced in this scene: eye and
// target within 1e18 of the scene's centre (Embree refuses rays from beyond 1.8e18), a view
// direction and an up vector that are not parallel.
void check_camera(const Scene& scene, const Camera& camera);
// The scene's own camera (its `# tpde-camera` comment); else, when the scene encloses its centre
// (at least 3/4 of the rays from it hit a surface), a wide view from inside along its longest
// free horizontal axis (through an opening where it has one); else one framing the bounding
// sphere from outside.
Camera default_camera(const Scene& scene);
// The --camera text form of a camera ("ex,ey,ez;tx,ty,tz;ux,uy,uz;fov"), which parse_camera reads back.
std::string format_camera(const Camera& camera);

struct RenderOptions {
  int width = 640, height = 480;
  double exposure = 0;  // multiplies radiance B/pi; 0: automatic, from what the view sees (render.cpp)
  std::optional<Camera> camera;
  bool progress = false;
  const Monitor* monitor = nullptr;  // the caller's progress and stop request (monitor.h), not owned
  // What the image shows: radiance B/pi; E/pi (black surfaces stay visible); or, of a solution with
  // spherical harmonics (Solution::sh), the direction light arrives from as a colour: (x, y, z)
  // of L1 / L0 (luminance) mapped from [-1, 1] to [0, 1], exposure 1 unless given.
  enum class Quantity { Radiosity, Irradiance, Direction };
  Quantity quantity = Quantity::Radiosity;
  bool shows_irradiance() const { return quantity != Quantity::Radiosity; }  // not B: no textures, no sky
  // What rays that leave the scene see: the sky's radiance above the horizon of `up` (as
  // Options::sky), black below it and without a sky.
  std::array<float, 3> sky{0.f, 0.f, 0.f};
  std::array<float, 3> up{0.f, 1.f, 0.f};
  bool linear = false;  // fill Image::linear (for EXR) instead of Image::rgb
};

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;   // sRGB, row-major from the top (empty with RenderOptions::linear)
  std::vector<float> linear;  // linear RGB radiance times the exposure, unclamped (with RenderOptions::linear)
  double exposure = 0;        // the exposure used
  Camera camera{};            // the camera used
};

// Renders the solution (throws OptionError for a size out of range or an unusable camera).
Image render_image(const Scene& scene, const Solution& sol, const RenderOptions& o);
// The exposure of a read-back result's render (`tpde-cl render`, the Python module): `given` where
// it is set (> 0); else, of the view the result kept (`same_view`) and its radiosity, the
// exposure of the image the solve made there (`kept`), so the picture is the solve's; else 0,
// the automatic exposure of the new view.
inline double read_back_exposure(double given, double kept, bool same_view, bool irradiance) {
  return given > 0 ? given : same_view && !irradiance ? kept : 0.0;
}
void write_png(std::ostream& out, const Image& image);
// OpenEXR, scanlines, ZIP-compressed, channels R G B: half floats (or 32-bit with full_float) of
// Image::linear. Throws std::runtime_error where the library fails.
void write_exr(std::ostream& out, const Image& image, bool full_float = false);
// Renders and writes `path` atomically. Returns the exposure used.
double render_png(const std::string& path, const Scene& scene, const Solution& sol, const RenderOptions& o);

}  // namespace tpde
