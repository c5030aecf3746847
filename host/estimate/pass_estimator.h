// The estimators as the solve sees them: each pass's segments go in, per-vertex sums accumulate
// (in sample-mesh order) over the passes. Two implementations: DiscEstimator (tpde: discs
// crossed by the paths, disc_estimator.h) and PhotonMapEstimator (impacts in a sphere,
// photon_map.h).
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/huge_alloc.h"
#include "common/progress.h"
#include "trace/segment.h"

namespace tpde {

// Sums over the passes, per sample vertex.
struct VertexSums {
  std::vector<std::array<double, 3>> sum;       // power of the counted segments (or impacts), per channel
  std::vector<std::array<double, 3>> sum_back;  // the same from the back (two-sided vertices)
  // tpde's clipped sides: the sums times the crossing point's (u, v) / r (moment_fit.h)
  std::vector<std::array<double, 3>> mom_u, mom_v, mom_u_back, mom_v_back;
  std::vector<std::array<double, 3>> sq, sq_back;  // the sums of the squares of those powers (standard errors)
  // Over the passes, the sum of the square of each pass's own sum: the spread between passes
  // scrambled independently (solve/replicate_error.h).
  std::vector<std::array<double, 3>> pass_sq, pass_sq_back;
  std::vector<uint64_t> hits, hits_back;  // crossings (impacts) counted, front and back
  std::vector<uint64_t> cand;             // segments (impacts) tested
  std::vector<uint64_t> corrected;        // crossings that took the boundary correction's area
  // The arrays' storage advised to use huge pages (common/huge_alloc.h), because zeroing them would
  // otherwise fault them in 4 KiB at a time on one core.
  explicit VertexSums(size_t n = 0) {
    for (auto* a : {&sum, &sum_back, &mom_u, &mom_v, &mom_u_back, &mom_v_back, &sq, &sq_back, &pass_sq, &pass_sq_back})
      assign_huge(*a, n, {0, 0, 0});
    for (auto* a : {&hits, &hits_back, &cand, &corrected}) assign_huge(*a, n, uint64_t(0));
  }
  size_t size() const { return sum.size(); }
};

// What a pass cost and what it built.
struct PassCounters {
  double bucket_seconds = 0, pair_seconds = 0, estimate_seconds = 0;  // building buckets, pairing tiles
  double build_seconds() const { return bucket_seconds + pair_seconds; }
  uint64_t binned_rays = 0, bucket_bytes = 0, dropped_copies = 0;
  int patches_per_face = 0, slabs = 0;
  float cell_aspect = 0.f;  // the grid cells' height / width (frames.h)
};

class PassEstimator {
 public:
  virtual ~PassEstimator() = default;
  virtual std::string name() const = 0;  // the device, as --stats reports it
  // Adds one pass's estimate to `sums`. `label` names the pass in progress lines.
  virtual void add_pass(const Segments& segs, VertexSums& sums, PassCounters& counters, const std::string& label,
                        ProgressSink progress) = 0;
  // The area each vertex's sum is divided by, front and back.
  virtual const std::vector<float>& disc_area() const = 0;
  virtual const std::vector<float>& disc_area_back() const = 0;
  // Each vertex's radius (of its disc, or the photon map's sphere).
  virtual const std::vector<float>& disc_radius() const = 0;
  // The local-linear fit's rows of the clipped sides (moment_fit.h), front or back; null when the
  // estimator has none (the photon map).
  virtual const std::vector<std::array<double, 3>>* fit_rows(bool /*back*/) const { return nullptr; }
  virtual size_t device_bytes() const { return 0; }
};

}  // namespace tpde
