// What a solve is asked to do: every setting of the computation, the device it runs on, and the
// error raised for a setting out of range. validate() checks every field; solve() calls it.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace tpde {

// A setting out of range or malformed. setting() is the Options field it concerns ("photons",
// "device", ...); what() says the accepted range in words.
class OptionError : public std::invalid_argument {
 public:
  OptionError(std::string setting, const std::string& what)
      : std::invalid_argument(what), setting_(std::move(setting)) {}
  const std::string& setting() const { return setting_; }

 private:
  std::string setting_;
};

// Where the disc tests run. Text forms: "auto" (PoCL when present, else the CPU), "cpu", "pocl",
// "opencl" (the first OpenCL device), "opencl:P:D" (platform P, device D).
struct DeviceSpec {
  enum class Kind { Auto, Cpu, Pocl, OpenCL };
  Kind kind = Kind::Auto;
  int platform = 0, device = 0;  // for OpenCL; -1 in both: the first device
  static DeviceSpec parse(const std::string& text);  // throws OptionError("device", ...)
  std::string str() const;
  bool operator==(const DeviceSpec&) const = default;
};

enum class EstimatorKind { Tpde, PhotonMap };

// A sun: the direction toward it (any length), the irradiance it gives a surface facing it
// (W/m^2 per channel) and its angular diameter; its radiance is uniform over that cone.
struct Sun {
  std::array<float, 3> direction{0.f, 1.f, 0.f};
  std::array<float, 3> irradiance{0.f, 0.f, 0.f};
  float diameter_degrees = 0.53f;
};

// Counts are 64-bit (a photon count near 2^64 cannot overflow anything); lengths and angles are
// doubles, so that validate() can refuse what would not survive the conversion to float (a radius
// of 1e-50 would become 0, the default).
struct Options {
  DeviceSpec device;                         // default: auto
  EstimatorKind estimator = EstimatorKind::Tpde;
  uint64_t photons = 1000000;
  double radius = 0;            // 0: default_radius(scene, photons)
  uint64_t seed = 1;
  uint64_t passes = 1;
  double max_edge = 0;          // 0: no refinement
  double crease_degrees = 30;
  uint64_t max_bounces = 64;
  bool plucker = true;
  int patches_per_face = 0;     // 0: chosen from radius and ray count
  int slabs = 0;                // depth slabs per patch (0: chosen)
  int tile_size = 64;
  uint64_t memory = 0;          // bytes the whole run may hold at its peak (0: no budget)
  uint64_t image_pixels = 0;    // a render the caller makes of the solution: the budget keeps room for it
  double image_bytes_per_pixel = 3;  // ... at this many bytes a pixel (PNG 3; EXR its floats and their encoding)
  bool concave_fix = true;      // paper 3.6.1
  bool boundary_fix = true;     // paper 3.6.2
  bool crease_fix = true;       // discs clipped to the free space at creases
  bool one_sided = false;       // only crossings from the front count (the paper); else both sides of
                                // every mesh that photons reach from behind
  bool two_sided_emitters = false;  // emitters emit from both sides, not only along the CCW normal
  bool progress = false;        // progress lines on stderr
  bool skip_convex_second_hits = true;  // do not search second hits after convex meshes
  bool grey_one_channel = true;  // carry one power channel when every material is grey
  // Distant lights (photons start on a disc outside the bounding sphere, so the scene shadows
  // them): a uniform sky of radiance `sky` (W/(m^2 sr) per channel) over the hemisphere around
  // `up`, and a sun.
  std::array<float, 3> sky{0.f, 0.f, 0.f};
  std::array<float, 3> up{0.f, 1.f, 0.f};
  std::optional<Sun> sun;
};

// Throws OptionError for the first setting that is not finite and in range.
void validate(const Options& o);

// The accepted range of a setting of Options, in the words validate() uses ("must be a whole
// number from 1 to 18446744073709551615"); empty for an unknown setting.
std::string option_range(const std::string& setting);

}  // namespace tpde
