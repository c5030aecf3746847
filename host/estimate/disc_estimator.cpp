// One pass of the tpde estimator: buckets, pairing, the back end, and the sums in mesh order.
#include "estimate/disc_estimator.h"

#include <chrono>

#include "common/progress.h"

namespace tpde {
namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
}  // namespace

DiscEstimator::DiscEstimator(Estimator& backend, const SampleMesh& mesh, DiscClips clips,
                             std::vector<float3> tri_normals, const DiscSetup& setup)
    : backend_(backend),
      clips_(std::move(clips)),
      tri_normals_(std::move(tri_normals)),
      setup_(setup),
      tiles_(make_tiles(mesh, setup.tile_size, clips_)) {}

void DiscEstimator::add_pass(const Segments& segs, VertexSums& sums, PassCounters& c, const std::string& label,
                             bool progress) {
  auto t0 = Clock::now();
  build_buckets(segs, tri_normals_, setup_.buckets, buckets_, scratch_);
  pair_tiles(tiles_, buckets_, setup_.radius);
  c.build_seconds += since(t0);
  c.patches_per_face = buckets_.patches_per_face;
  c.slabs = buckets_.slabs;
  c.binned_rays += buckets_.ray_count();
  c.bucket_bytes = std::max<uint64_t>(c.bucket_bytes, buckets_.bytes());

  t0 = Clock::now();
  {
    Progress prog(label, tiles_.tile_count(), progress, "tiles");
    backend_.estimate(tiles_, buckets_, EstimateParams{setup_.radius, setup_.eps, setup_.flags, &prog}, out_);
  }
  c.estimate_seconds += since(t0);
  for (size_t i = 0; i < tiles_.order.size(); ++i) {
    const uint32_t v = tiles_.order[i];
    sums.sum[v][0] += out_.sum[i].x, sums.sum[v][1] += out_.sum[i].y, sums.sum[v][2] += out_.sum[i].z;
    sums.hits[v] += out_.hits[i];
    sums.cand[v] += out_.cand[i];
    sums.corrected[v] += out_.corrected[i];
  }
}

}  // namespace tpde
