// The whole computation and its result: sample mesh, photon tracing, bucketing and estimation in
// passes whose sums add up, then irradiance E = sum(phi) / (pi r^2), its standard error and
// radiosity B = pi Le + rho E per vertex, with the run's statistics.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "options.h"
#include "sample_mesh.h"
#include "scene.h"

namespace tpde {

struct Stats {
  std::string device;
  uint64_t photons = 0, segments = 0, vertices = 0, triangles = 0, capped_photons = 0, escaped_segments = 0;
  uint64_t candidates = 0, hits = 0, bucket_bytes = 0, device_bytes = 0, clipped_vertices = 0;
  uint64_t fitted_vertices = 0;  // clipped disc sides that took the local-linear fit
  uint64_t fit_fallbacks = 0;    // clipped disc sides it left to the plain estimate (ill-conditioned)
  uint64_t refine_rounds = 0, refined_vertices = 0;  // --refine auto: rounds run, vertices added
  double refine_seconds = 0;
  // --refine auto: passes it traced again, passes' segments it kept for its rounds (solve/refinement.cpp)
  uint64_t refine_traced_passes = 0, refine_kept_passes = 0;
  std::string corrections;
  uint64_t passes = 0, memory_passes = 0;
  uint64_t rounds = 1;     // rounds of Options::photons traced (1 without a target or a time limit)
  std::string stopped_by;  // why the rounds stopped: "target", "time", "photons" (index space), "interrupt"
                           // (Monitor::stop_rounds); "" without rounds
  int patches_per_face = 0, slabs = 0;
  uint32_t tile_size = 0;  // vertices per tile of tpde's estimator (0: photon map)
  double cell_aspect =
      0;             // tpde's bucket grid cells, height / width (1: square, more where rays are sparse; 0: photon map)
  int channels = 3;  // power channels carried: 1 when every material is grey
  uint64_t boundary_corrected = 0;  // crossings whose origin plane cut the disc (the rest: plain area)
  uint64_t binned_rays = 0;         // segment copies in the buckets (one per slab a segment reaches)
  uint64_t dropped_copies = 0;      // copies not stored: in cells no disc reads
  uint64_t convex_meshes = 0, second_hits_skipped = 0;
  uint64_t two_sided_meshes = 0, two_sided_vertices = 0, back_hits = 0;  // the back sides estimated
  // Photon segments from the scene's own emitters, and those that left the scene (the leak
  // figure); sky and sun photons, and those that missed the scene altogether.
  uint64_t local_segments = 0, local_escaped_segments = 0, distant_photons = 0, distant_missed_photons = 0;
  double open_fraction = 0;  // rays from the scene centre that hit nothing (0: looks closed)
  uint64_t bytes_per_segment = 0;
  double radius = 0, eps = 0;             // the median disc radius, and its plane tolerance's disc term
  double radius_min = 0, radius_max = 0;  // over the vertices (the same as radius with --radius)
  double radius_seconds = 0;              // choosing the radii from the pilot (part of build_seconds)
  // Contact splits (scene/contact_split.h): vertices they added, before the solve and in the
  // refinement, and their seconds.
  uint64_t contact_vertices = 0;
  std::vector<std::string> light_groups;  // --groups: the groups' names, in the solution's order
  uint64_t duplicate_faces = 0;           // faces the sample mesh left out for repeating another's corners
  double contact_seconds = 0;
  // --direct rays: the shadow rays' seconds (refinement's new vertices included), rays and samples.
  double direct_seconds = 0;
  uint64_t direct_rays = 0, direct_samples = 0;
  double reflectance_seconds = 0;  // the vertices' texture averages (vertex_reflectance; after the estimate)
  // The relative errors of the vertex sides counted by error_summary (below), and its outliers
  // (their sides, their fraction of the counted area, and per mesh: its name, sides, area fraction).
  uint64_t error_sides = 0;
  bool error_measured = false;  // kMinCrossings a side, or discs that carry nothing (see below)
  double error_rms = 0, error_p50 = 0, error_p90 = 0, error_p99 = 0, error_max = 0;
  double error_noise = 0, error_bias = 0;  // the RMS's parts
  uint64_t error_outliers = 0;
  double error_outlier_area = 0;
  struct OutlierMesh {
    std::string mesh;
    uint64_t sides = 0;
    double area = 0;
  };
  std::vector<OutlierMesh> error_outlier_meshes;
  // With rounds: the error of the last round, on the mesh before any refinement (what the rounds
  // judged), and the error more photons cannot lower (the shadow rays' and the discs' bias).
  double round_error = 0, error_floor = 0;
  double trace_seconds = 0, build_seconds = 0, estimate_seconds = 0, total_seconds = 0;
  // Parts of build_seconds: the Embree scene, the pilot trace, the crease probes, the buckets and
  // the tile pairing (of every pass).
  double embree_seconds = 0, pilot_seconds = 0, clip_seconds = 0, bucket_seconds = 0, pair_seconds = 0;
  // Filled by the caller that writes the outputs: the exposure of the vertex colours, and the
  // camera (--camera text form) and exposure of the render, if one was made.
  double exposure = 0, image_exposure = 0;
  std::string camera;
  // Processes that shared the solve (ranks.h) and each one's trace and estimate seconds, in rank
  // order (the *_seconds above are rank 0's own).
  uint64_t ranks = 1;
  std::vector<double> rank_trace_seconds, rank_estimate_seconds;
  std::string to_json() const;  // the --stats document (README lists the fields)
};

// Per sample vertex, both sides: the front is the side the vertex normal points to, the back the
// other (zero where the back was not estimated: --one-sided, or meshes no photon reaches from behind).
struct Solution {
  SampleMesh mesh;
  std::vector<std::array<double, 3>> irradiance, irradiance_back;  // W/m^2 per channel
  std::vector<std::array<double, 3>> radiosity, radiosity_back;    // B = pi Le + rho E
  // The standard error of the irradiance, W/m^2 per channel: each photon adds an independent term
  // to a vertex's sum, so Var E = (P / A)^2 (sum (w f)^2 - (sum w f)^2 / N) over its crossings'
  // weights w f, N photons, P the power scale and A the disc area (radiosity's is rho times it).
  // A side no segment crossed reads 0 with the bar of 1.15 crossings of the run's mean weight (the
  // one-sided 68% Poisson bound of a count of 0), not 0.
  std::vector<std::array<double, 3>> irradiance_stderr, irradiance_stderr_back;
  // The disc's smoothing bias (signed, W/m^2 per channel: the estimate minus the irradiance at the
  // vertex, to second order; solve/smoothing_bias.h), not in irradiance_stderr. The combined error
  // of a side is sqrt(stderr^2 + bias^2).
  std::vector<std::array<double, 3>> irradiance_bias, irradiance_bias_back;
  // With --direct rays (Options::direct): the part of irradiance* from the shadow rays (the rest
  // is the discs' light after a diffuse bounce); empty otherwise.
  std::vector<std::array<double, 3>> irradiance_direct, irradiance_direct_back;
  std::vector<uint64_t> hits, hits_back;         // crossings counted per vertex
  std::vector<float> disc_area, disc_area_back;  // area each vertex's sum was divided by
  std::vector<float> disc_radius;                // each vertex's disc radius
  std::vector<uint8_t> two_sided;                // 1 where the back side was estimated
  // With light groups (Options::groups), each group's part of the light: irradiance, its standard
  // error and radiosity (its own emitters' pi Le included), both sides. The groups add up to the
  // total but for rounding.
  struct Group {
    std::string name;
    std::vector<std::array<double, 3>> irradiance, irradiance_back, irradiance_stderr, irradiance_stderr_back;
    std::vector<std::array<double, 3>> radiosity, radiosity_back;
  };
  std::vector<Group> groups;
  // With --sh (Options::sh), each vertex side's L1 spherical harmonics of its incident light,
  // sh[v][k][c] for coefficient k, channel c, in three.js's order (l, m) = (0, 0), (1, -1), (1, 0),
  // (1, 1): k = 0 is the irradiance E itself, and k = 1, 2, 3 the y, z and x world components of
  // the irradiance-weighted incident direction, integral of L(w) cos(theta) w dw (W/m^2). Multiply
  // by 0.282095 (k = 0) and 0.488603 (k = 1..3) for the orthonormal SH coefficients of
  // L(w) cos(theta). Empty without --sh.
  using Sh1 = std::array<std::array<double, 3>, 4>;
  std::vector<Sh1> sh, sh_back;
  std::vector<std::string> warnings;  // one line each, for the user
  Stats stats;
};

// The relative error of a solution, over its surface. Per vertex side (the front of every vertex,
// the back where it was estimated): |sigma| / |E| over the three channels (Euclidean norm; sigma /
// E on a grey scene), sigma the combined error sqrt(stderr^2 + bias^2) (the photons' and the
// shadow rays' noise, and the discs' smoothing bias). Each
// side weighs by its vertex's area (a third of its triangles'); the sides counted are those whose
// |E| is at least 1% of the area-weighted mean (dark corners do not dominate it, unlit sides do
// not count). A side whose relative error exceeds kOutlierError measured nothing (a clipped corner
// few photons cross): it is an outlier, counted with its area and mesh, and left out of the RMS
// and the percentiles, which are area-weighted. --target-error X is met when the RMS is at most X
// and outliers cover at most kMaxOutlierArea of the counted area, once the photons crossed the
// discs kMinCrossings times per counted side on average: a spread of fewer says nothing (one
// photon's is 0). Where the shadow rays carry the direct light and nothing in the scene reflects,
// the discs' part is exactly 0 and needs no crossings.
constexpr uint64_t kMinCrossings = 10;
constexpr double kOutlierError = 1.0, kMaxOutlierArea = 0.01;
struct ErrorOutliers {
  uint32_t mesh = 0;   // scene mesh
  uint64_t sides = 0;  // its outlier sides
  double area = 0;     // their area, a fraction of the counted sides'
};
struct ErrorSummary {
  uint64_t sides = 0;                         // vertex sides counted, outliers included
  double rms = 0, p50 = 0, p90 = 0, p99 = 0;  // over the counted sides that are not outliers
  double rms_noise = 0, rms_bias = 0;         // the parts of rms: its noise and its bias alone
  double max = 0;                             // over all counted sides
  uint64_t outliers = 0;
  double outlier_area = 0;                    // a fraction of the counted sides' area
  std::vector<ErrorOutliers> outlier_meshes;  // the most area first
  bool meets(double target) const { return sides > 0 && rms <= target && outlier_area <= kMaxOutlierArea; }
};
ErrorSummary error_summary(const Solution& s);
// The same with `noise` and `noise_back` (per vertex, W/m^2 per channel; empty: none) in place of
// the solution's standard errors: the part of the error that more photons cannot lower.
ErrorSummary error_summary(const Solution& s, const std::vector<std::array<double, 3>>& noise,
                           const std::vector<std::array<double, 3>>& noise_back);

// The default disc radius for a photon count: 0.038 R (N / 1e6)^(-1/6), R the bounding-sphere radius.
float default_radius(const Scene& s, uint64_t photons);

using Logger = std::function<void(const std::string&)>;
// Validates the options (OptionError), then runs the passes. Throws std::runtime_error for what
// the scene and options cannot do together (a memory budget too small for the scene, no device).
class Ranks;  // ranks.h
// With `ranks` (ranks.h), the solve is shared by that many processes; rank 0's solution is the
// answer.
Solution solve(const Scene& scene, const Options& o, const Logger& log = nullptr, Ranks* ranks = nullptr);
// The same at sample points of the caller's (a mesh of the scene's surfaces, such as the refined
// Solution::mesh of an earlier solve): o.max_edge is not applied, o.refine still is.
Solution solve_on(const Scene& scene, const Options& o, SampleMesh points, const Logger& log = nullptr,
                  Ranks* ranks = nullptr);

}  // namespace tpde
