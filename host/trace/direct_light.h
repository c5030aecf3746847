// Direct light at the sample vertices by shadow rays (next-event estimation), so that the photon
// discs carry only the light after a diffuse bounce (--direct rays, the default). A disc of any
// radius smooths the sharp edges of direct shadows; a few occlusion rays at the vertex do not.
//
// Per vertex side (x, n), each sample adds: one point on the area emitters (chosen by power),
// weighted against the cosine direction by the power heuristic; one cosine direction, whose ray
// adds what it sees of an emitter (weighted alike) or, leaving the scene above the horizon, the
// sky; one direction in the sun's cone. Rays pass thin glass with its transmittance, as the
// photons do. Samples are sixteen independently scrambled Sobol sequences per vertex side, so E
// after N samples depends on (seed, vertex, side) alone, and its standard error comes from the
// spread of the sixteen sequences' means (15 degrees of freedom). Every side takes min_samples
// (rounded up to a multiple of sixteen); sides whose standard error is above a target share
// (DirectSampling: 2%) of the larger of their E and a tenth of the mean then double theirs, up to
// a cap.
#pragma once
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include <tpde/sample_mesh.h>
#include <tpde/scene.h>

#include "common/progress.h"
#include "estimate/side_sums.h"
#include "trace/embree_scene.h"
#include "trace/emitters.h"
#include "trace/light_groups.h"

namespace tpde {

// Per sample vertex: the direct irradiance of both sides (the back's zero where it is not
// estimated), its standard error (W/m^2 per channel) and the samples each side took.
struct DirectSides {
  std::vector<std::array<double, 3>> e, e_back, se, se_back;
  std::vector<uint32_t> samples, samples_back;
  // With light groups, each group's part of e and its standard error, group g of vertex v at
  // v * groups + g (the error: the side's, scaled by the square root of the group's share of the
  // samples' variance).
  size_t groups = 0;
  std::vector<std::array<double, 3>> group_e, group_e_back, group_se, group_se_back;
  // With directions (DirectLight::set_directions), each side's mean over its samples of their part
  // of e times the direction it arrived from (W/m^2, per world axis and channel); empty otherwise.
  std::vector<DirSums> dir, dir_back;
  size_t size() const { return e.size(); }
  void append(const DirectSides& more);
};

// How many samples a side takes: min_samples, then doubling while its standard error is above
// target_relative of the larger of its E and a tenth of the mean, up to max_factor times
// min_samples.
struct DirectSampling {
  uint64_t min_samples = 16;
  double target_relative = 0.02;
  uint32_t max_factor = 8;
  // The sampling that gives the shadow rays their share of a run's --target-error X, the discs the
  // rest: X / sqrt(2) per side where that is below the 2% default (the two parts add in
  // quadrature), with the cap raised alike (the error falls as 1 / sqrt(samples)).
  static DirectSampling for_target(uint64_t min_samples, double target_error);
};

class DirectLight {
 public:
  // crease_degrees: faces closer than that to a vertex's tangent plane are never grazed by its
  // rays (the sample mesh's crease angle); others through the vertex push its rays' start off them.
  DirectLight(const Scene& scene, const DistantLights& lights, bool two_sided_emitters, uint64_t seed,
              const DirectSampling& sampling, float crease_degrees);
  // Vertices [first, m.size()) of m; two_sided[k] for vertex first + k says whether its back is
  // estimated. Progress ("shadow rays", two steps a vertex) goes to `progress`.
  DirectSides estimate(const SampleMesh& m, size_t first, const std::vector<uint8_t>& two_sided,
                       ProgressSink progress = {}) const;
  uint64_t rays() const { return rays_.load(); }
  // Light groups to keep apart (light_groups.h; null: none), not owned.
  void set_groups(const LightGroups* g) { groups_ = g; }
  // Whether estimate() returns the sides' direction sums (DirectSides::dir).
  void set_directions(bool on) { directions_ = on; }

 private:
  // A side's samples in kReplicates independently scrambled replicates (sample k in replicate
  // k mod kReplicates): E is their mean, its error the spread of the replicates' means, which is
  // honest for scrambled Sobol points where the spread of single samples overstates it.
  static constexpr int kReplicates = 16;
  struct Side {
    std::array<std::array<double, 3>, kReplicates> sum{};
    std::array<std::array<double, 3>, 3> dir{};  // over all samples: their e times their direction's axis
    uint32_t n = 0;
  };
  // Samples [from, to) of side `side` of vertex v at (x, n).
  // x is the rays' start (surface_start.h), n the side's normal.
  // With groups, `gs` (groups_->size() * 6 + 3 numbers) adds each group's sum and sum of squares
  // over the samples, then the total's sum of squares.
  void add_samples(Side& s, float3 x, float3 n, uint64_t v, int side, uint32_t from, uint32_t to,
                   double* gs = nullptr) const;
  // What the cosine ray from o along w sees, added to e: an emitter (weighted against the point
  // samples by the power heuristic) or the sky, through thin glass.
  // With groups, each group's part also into ge (3 numbers a group).
  void cosine_light(float3 o, float3 n, float3 w, std::array<double, 3>& e, double* ge = nullptr) const;
  // The fraction passing from o along d up to tfar through thin glass (0: an opaque face).
  std::array<float, 3> transmittance(float3 o, float3 d, float tfar) const;
  double light_pdf(uint32_t tri, float d, float cos_y) const;

  const Scene& scene_;
  EmbreeScene rtc_;
  // The emitting triangles alone (emitters_[k] is its primitive k), for the cosine rays that only
  // an emitter can add to: the nearest one along the ray, then one occlusion ray up to it, costs
  // less than the nearest hit among all the scene's triangles (null with glass, which needs the
  // layers along the ray).
  std::unique_ptr<EmbreeScene> emitter_rtc_;
  bool sky_ = false;
  DistantLights lights_;
  bool two_sided_;
  uint64_t seed_;
  uint32_t min_samples_, max_samples_;
  double target_relative_;
  float hair_;
  bool glass_ = false;
  std::vector<float3> fn_;
  std::vector<uint32_t> emitters_;
  std::vector<double> cdf_;
  std::vector<double> prob_;  // per scene triangle
  double total_ = 0;
  float cos_sun_ = 1.f, cos_crease_ = 0.f;
  mutable std::atomic<uint64_t> rays_{0};
  const LightGroups* groups_ = nullptr;
  bool directions_ = false;
};

}  // namespace tpde
