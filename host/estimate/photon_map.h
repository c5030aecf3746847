// The photon-map estimator (paper 5), for comparison: the same traced photons, their surface
// impacts in a kd-tree (nanoflann), and at each vertex the power of every impact within a sphere
// of radius r whose incoming direction faces the vertex normal (and, for a two-sided vertex,
// separately those arriving from the back), divided by pi r^2. As in the
// paper, the search keeps all photons in the sphere (no k-nearest cut-off).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include <tpde/sample_mesh.h>

#include "estimate/pass_estimator.h"
#include "trace/segment.h"

namespace tpde {

struct PhotonMapResult {
  std::vector<std::array<double, 3>> sum, sum_back;  // per sample vertex: impacts on the front, on the back
  std::vector<std::array<double, 3>> sq, sq_back;    // the sums of their squared powers
  std::vector<uint32_t> hits, hits_back, cand;       // impacts counted (front, back) / impacts in the sphere
  double build_seconds = 0, query_seconds = 0;
};

// two_sided: per vertex, 1 when impacts arriving on the back are summed too (empty: none).
PhotonMapResult photon_map_estimate(SegmentSpan segs, const SampleMesh& m, float r,
                                    const std::vector<uint8_t>& two_sided = {});
// The same with a radius per vertex.
PhotonMapResult photon_map_estimate(SegmentSpan segs, const SampleMesh& m, const std::vector<float>& radii,
                                    const std::vector<uint8_t>& two_sided = {});

// The photon map as a solve's estimator: each pass's impacts, summed over passes.
class PhotonMapEstimator final : public PassEstimator {
 public:
  PhotonMapEstimator(const SampleMesh& mesh, std::vector<float> radii, std::vector<uint8_t> two_sided);
  std::string name() const override { return "cpu (photon map)"; }
  void add_pass(SegmentSpan segs, VertexSums& sums, PassCounters& counters, const std::string& label,
                ProgressSink progress) override;
  const std::vector<float>& disc_area() const override { return area_; }
  const std::vector<float>& disc_area_back() const override { return area_; }
  const std::vector<float>& disc_radius() const override { return radius_; }

 private:
  const SampleMesh& mesh_;
  std::vector<float> radius_;
  std::vector<uint8_t> two_sided_;
  std::vector<float> area_;
};

}  // namespace tpde
