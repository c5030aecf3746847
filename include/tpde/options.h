// What a solve is asked to do: every setting of the computation, the device it runs on, and the
// error raised for a setting out of range. validate() checks every field against its range
// (host/solve/option_ranges.cpp, one table); solve() calls it.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "monitor.h"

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
  int platform = 0, device = 0;                      // for OpenCL; -1 in both: the first device
  static DeviceSpec parse(const std::string& text);  // throws OptionError("device", ...)
  std::string str() const;
  bool operator==(const DeviceSpec&) const = default;
};

enum class EstimatorKind { Tpde, PhotonMap };

// How photons draw their numbers: Sobol (the first draws, emission and first bounce, from a
// scrambled Sobol sequence indexed by the photon; the rest pseudo-random) or Random (all from the
// photon's pseudo-random stream). Both depend on the seed and the photon's index alone.
enum class Sampler { Sobol, Random };

// Where the disc radius comes from without --radius: Pilot, one per vertex from the pilot photons
// (host/solve/vertex_radius.h); Sphere, one for the scene, default_radius (the bounding sphere).
enum class RadiusRule { Pilot, Sphere };

// What happens to the sample mesh after a first estimate: nothing, or split where the estimate
// says the light changes (host/scene/adaptive_refine.h), re-estimating from the same photons.
enum class Refine { None, Auto };

// Where the direct light (the photons' first flight from an emitter, the sky or the sun, through
// thin glass) comes from: Rays, shadow rays at every vertex side (host/trace/direct_light.h), the
// photon discs then holding only the light after a diffuse bounce; Photons, the discs alone (the
// paper).
enum class Direct { Rays, Photons };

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
  DeviceSpec device;  // default: auto
  EstimatorKind estimator = EstimatorKind::Tpde;
  uint64_t photons = 1000000;
  double radius = 0;                            // > 0: this radius at every vertex; 0: by radius_rule
  RadiusRule radius_rule = RadiusRule::Sphere;  // bench/real_accuracy.sh: the sphere rule wins on every real scene
  uint64_t seed = 1;
  Sampler sampler = Sampler::Sobol;  // bench/sampler.sh: less error at equal photons on the exact scenes
  uint64_t passes = 1;
  // Sobol photons are traced in at least this many passes (at most one per photon), each scrambled
  // independently: the spread between them is what the error bars measure (solve/replicate_error.h).
  // 1: one scramble over all passes, a little more accurate without --direct rays, and bars from
  // the sums of squares, which are then too wide.
  uint64_t replicates = 4;  // bench/stderr.sh: honest bars at half the cost in accuracy of 8
  // Rounds: with either set, photons are traced in rounds of `photons` each (photons k N .. (k+1) N
  // of the same seed, each round in `passes` passes), until the error of error_summary (solution.h)
  // is at most target_error, or another round would end after time_limit seconds from the start of
  // the solve, or the photon index would pass 2^64 - 1. 0: off.
  double target_error = 0;  // a relative standard error (0: off)
  double time_limit = 0;    // seconds (0: off)
  double max_edge = 0;      // 0: no refinement
  Refine refine = Refine::Auto;
  uint64_t max_vertices = 0;  // Auto's budget of sample vertices (0: 500,000, or what the memory holds)
  double crease_degrees = 30;
  uint64_t max_bounces = 64;
  Direct direct = Direct::Rays;
  uint64_t direct_samples = 16;      // Rays: the samples every vertex side takes at least (up to 8x where noisy)
  bool plucker = false;              // the Plücker pre-test before the exact disc test (--pretest plucker)
  int patches_per_face = 0;          // 0: chosen from radius and ray count
  int slabs = 0;                     // depth slabs per patch (0: chosen)
  int tile_size = 0;                 // vertices per tile (0: the back end's, Estimator::preferred_tile_size)
  uint64_t memory = 0;               // bytes the whole run may hold at its peak (0: no budget)
  uint64_t image_pixels = 0;         // a render the caller makes of the solution: the budget keeps room for it
  double image_bytes_per_pixel = 3;  // ... at this many bytes a pixel (PNG 3; EXR its floats and their encoding)
  bool concave_fix = true;           // paper 3.6.1
  bool boundary_fix = true;          // paper 3.6.2
  bool crease_fix = true;            // discs clipped to the free space at creases
  bool moment_fit = false;           // clipped discs: the local-linear fit's value at the vertex, not the mean
  bool contact_split = true;         // split the sample mesh along contact lines (scene/contact_split.h)
  bool one_sided = false;            // only crossings from the front count (the paper); else both sides of
                                     // every mesh that photons reach from behind
  bool two_sided_emitters = false;   // emitters emit from both sides, not only along the CCW normal
  // Light groups kept apart in the solution (Solution::groups): "" none; "emitters", "materials",
  // or a list "A;B=x,y;..." (host/trace/light_groups.h).
  std::string groups;
  // L1 spherical harmonics of the incident light per vertex side (Solution::sh).
  bool sh = false;
  bool progress = false;                // progress lines on stderr
  const Monitor* monitor = nullptr;     // the caller's progress and stop request (monitor.h), not owned
  bool skip_convex_second_hits = true;  // do not search second hits after convex meshes
  bool grey_one_channel = true;         // carry one power channel when every material is grey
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
