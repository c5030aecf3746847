// One pass of the tpde estimator: buckets, pairing, the back end, and the sums in mesh order.
#include "estimate/disc_estimator.h"

#include <cfloat>
#include <chrono>

#include "common/progress.h"

namespace tpde {
namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
}  // namespace

float plane_tolerance(float radius) { return 1e-3f * radius; }

DiscSetup disc_setup(const Options& o, float radius, float scene_radius, int channels, size_t expected_rays) {
  DiscSetup ds;
  ds.flags = (o.concave_fix ? TP_CONCAVE_FIX : 0u) | (o.concave_fix && o.crease_fix ? TP_CONCAVE_NEAR : 0u) |
             (o.boundary_fix ? TP_BOUNDARY_FIX : 0u) | (o.plucker ? TP_PLUCKER : 0u) | (o.sh ? TP_DIRECTIONS : 0u);
  ds.buckets.radius = radius;
  ds.buckets.scene_radius = scene_radius;
  ds.buckets.patches_per_face = o.patches_per_face;
  ds.buckets.slabs = o.slabs;
  ds.buckets.channels = channels;
  ds.buckets.expected_rays = expected_rays;
  ds.tile_size = uint32_t(o.tile_size);
  return ds;
}

DiscEstimator::DiscEstimator(Estimator& backend, const SampleMesh& mesh, DiscClips clips,
                             std::vector<float3> tri_normals, const DiscSetup& setup, BucketStorage* storage)
    : backend_(backend),
      clips_(std::move(clips)),
      tri_normals_(std::move(tri_normals)),
      setup_(setup),
      tiles_(make_tiles(mesh, setup.tile_size ? setup.tile_size : backend.preferred_tile_size(mesh.size()), clips_,
                        std::move(clips_.radii))),
      store_(storage ? storage : &own_) {
  // Frames and pairing depend on the discs only: once for every pass.
  const auto t0 = Clock::now();
  frames_ = make_frames(tiles_.vpos, tiles_.vnrm, tiles_.vside, tiles_.vrad, setup_.buckets);
  pair_tiles(tiles_, frames_, mask_);
  pair_seconds_ = since(t0);
  std::vector<float>().swap(clips_.radii);  // the tiles hold the free radii
}

DiscEstimator::CopyCounts DiscEstimator::count_copies(SegmentSpan segs) const {
  RayBuckets b;
  BucketScratch sc;
  build_buckets(segs, tri_normals_, frames_, &mask_, setup_.buckets.channels, b, sc);
  return CopyCounts{b.count + b.dropped, b.count};
}

void DiscEstimator::add_pass(SegmentSpan segs, VertexSums& sums, PassCounters& c, const std::string& label,
                             ProgressSink progress) {
  run_pass(segs, {}, sums, nullptr, c, label, progress);
}

void DiscEstimator::add_pass_groups(SegmentSpan segs, std::span<const uint64_t> ends, VertexSums& sums,
                                    std::vector<VertexSums>& groups, PassCounters& c, const std::string& label,
                                    ProgressSink progress) {
  run_pass(segs, ends, sums, &groups, c, label, progress);
}

void DiscEstimator::run_pass(SegmentSpan segs, std::span<const uint64_t> ends, VertexSums& sums,
                             std::vector<VertexSums>* groups, PassCounters& c, const std::string& label,
                             ProgressSink progress) {
  // Only copies in cells some disc reads are kept (the mask of the pairing).
  RayBuckets& B = store_->buckets;
  auto t0 = Clock::now();
  {
    // Progress by stage: the label's pass suffix ("estimating 2/3") kept.
    Progress prog("bucketing" + label.substr(std::min(label.size(), std::string("estimating").size())), 4, progress,
                  "stages");
    build_buckets(segs, tri_normals_, frames_, &mask_, setup_.buckets.channels, B, store_->scratch, &prog, ends);
  }
  c.bucket_seconds += since(t0);
  t0 = Clock::now();
  drop_empty_entries(tiles_, B);
  c.pair_seconds += since(t0) + pair_seconds_;
  pair_seconds_ = 0;  // the once-per-solve pairing counts in the first pass
  c.dropped_copies += B.dropped;
  c.patches_per_face = B.patches_per_face;
  c.slabs = B.slabs;
  c.cell_aspect = frames_.cell_aspect;
  c.binned_rays += B.ray_count();
  c.bucket_bytes = std::max<uint64_t>(c.bucket_bytes, B.bytes());

  t0 = Clock::now();
  {
    Progress prog(label, tiles_.tile_count(), progress, "tiles");
    backend_.estimate(tiles_, B, EstimateParams{setup_.flags, &prog, groups ? uint32_t(groups->size()) : 0u}, out_);
  }
  c.estimate_seconds += since(t0);
  if (!out_.dir.empty()) {
    sums.make_directional();
    for (size_t i = 0; i < tiles_.order.size(); ++i) {
      const uint32_t v = tiles_.order[i];
      sums.dir[v] += out_.dir_side(i, false);
      sums.dir_back[v] += out_.dir_side(i, true);
    }
  }
  const bool grey = setup_.buckets.channels == 1;
  for (size_t i = 0; i < tiles_.order.size(); ++i) {
    const uint32_t v = tiles_.order[i];
    sums.cand[v] += out_.cand[i];
    sums.corrected[v] += out_.corrected[i];
    if (!groups) {
      sums.front[v] += out_.side(i, false);
      sums.back[v] += out_.side(i, true);
      continue;
    }
    // The total's sums are its groups' (double sums of each group's float sums), so that they add up.
    for (int side = 0; side < 2; ++side) {
      SideSums total = out_.side(i, side != 0);  // its moments and directions
      total.sum = total.sq = {0, 0, 0};
      total.hits = 0;
      for (uint32_t g = 0; g < groups->size(); ++g) {
        const SideSums part = out_.group_side(i, g, side != 0, grey);
        for (int k = 0; k < 3; ++k) total.sum[k] += part.sum[k], total.sq[k] += part.sq[k];
        total.hits += part.hits;
        ((*groups)[g].*(side ? &VertexSums::back : &VertexSums::front))[v] += part;
      }
      for (int k = 0; k < 3; ++k) total.pass_sq[k] = total.sum[k] * total.sum[k];
      (sums.*(side ? &VertexSums::back : &VertexSums::front))[v] += total;
    }
  }
}

}  // namespace tpde
