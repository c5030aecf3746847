// The photon-map estimator (paper 5), for comparison: the same traced photons, their surface
// impacts in a kd-tree (nanoflann), and at each vertex the power of every impact within a sphere
// of radius r whose incoming direction faces the vertex normal, divided by pi r^2. As in the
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
  std::vector<std::array<double, 3>> sum;  // per sample vertex
  std::vector<uint32_t> hits, cand;        // impacts counted / impacts in the sphere
  double build_seconds = 0, query_seconds = 0;
};

PhotonMapResult photon_map_estimate(const Segments& segs, const SampleMesh& m, float r);

// The photon map as a solve's estimator: each pass's impacts, summed over passes.
class PhotonMapEstimator final : public PassEstimator {
 public:
  PhotonMapEstimator(const SampleMesh& mesh, float r);
  std::string name() const override { return "cpu (photon map)"; }
  void add_pass(const Segments& segs, VertexSums& sums, PassCounters& counters, const std::string& label,
                bool progress) override;
  const std::vector<float>& disc_area() const override { return area_; }

 private:
  const SampleMesh& mesh_;
  float r_;
  std::vector<float> area_;
};

}  // namespace tpde
