// The tpde estimator of a solve (paper 3): once, the patch frames are sized to the discs
// (frames.h) and the vertex tiles paired with them (tiles.h); per pass, the segments are bucketed
// into the cells the discs read (buckets.h) and a back end (estimator.h: the CPU loop or an OpenCL
// device) counts the crossings of every disc; the tile-order results are added to the per-vertex
// sums. Buckets and their scratch are reused from pass to pass.
#pragma once
#include <memory>

#include <tpde/options.h>
#include <tpde/sample_mesh.h>

#include "estimate/buckets.h"
#include "estimate/disc_clip.h"
#include "estimate/estimator.h"
#include "estimate/pass_estimator.h"
#include "estimate/tiles.h"

namespace tpde {

// The radii are the clips' (DiscClips::radius, one per vertex); buckets.radius is a typical one.
struct DiscSetup {
  uint32_t flags = 0;      // TP_CONCAVE_FIX | TP_BOUNDARY_FIX | TP_PLUCKER
  BucketParams buckets;    // typical radius and scene radius, patches, slabs, channels
  uint32_t tile_size = 0;  // 0: the back end's preferred_tile_size
};

// The disc term of the plane tolerance, 1e-3 r: each vertex takes the larger of it and the
// rounding of its own coordinates (tp_plane_tolerance, kernels/disc_math.h).
float plane_tolerance(float radius);
// The setup a solve with options `o` uses for discs of typical radius `radius` (corrections, Plücker, buckets).
// expected_rays: segments per pass (0: unknown), for the patch count and the cell budget.
DiscSetup disc_setup(const Options& o, float radius, float scene_radius, int channels, size_t expected_rays = 0);

class DiscEstimator final : public PassEstimator {
 public:
  // `backend` must outlive the estimator; tri_normals are the scene triangles' unit normals.
  // `storage`, when given, holds the buckets (and must outlive the estimator); else it owns its own.
  DiscEstimator(Estimator& backend, const SampleMesh& mesh, DiscClips clips, std::vector<float3> tri_normals,
                const DiscSetup& setup, BucketStorage* storage = nullptr);
  std::string name() const override { return backend_.name(); }
  void add_pass(SegmentSpan segs, VertexSums& sums, PassCounters& counters, const std::string& label,
                ProgressSink progress) override;
  // The groups in one walk: each bucketed ray carries its group, and the back end keeps each
  // group's sums beside the total's.
  void add_pass_groups(SegmentSpan segs, std::span<const uint64_t> ends, VertexSums& sums,
                       std::vector<VertexSums>& groups, PassCounters& counters, const std::string& label,
                       ProgressSink progress) override;
  const std::vector<float>& disc_area() const override { return clips_.front.area; }
  const std::vector<float>& disc_area_back() const override { return clips_.back.area; }
  const std::vector<float>& disc_radius() const override { return clips_.radius; }
  const std::vector<std::array<double, 3>>* fit_rows(bool back) const override {
    return back ? &clips_.back.fit : &clips_.front.fit;
  }
  size_t device_bytes() const override { return backend_.device_bytes(); }
  const Tiles& tiles() const { return tiles_; }
  const DiscSetup& setup() const { return setup_; }
  const RayBuckets& buckets() const { return store_->buckets; }
  // Its buckets' arrays, their pages already faulted in, for the estimator that follows (the
  // refinement's rounds); this one then holds none and runs no more passes.
  BucketStorage take_storage() { return std::move(*store_); }
  const BucketFrames& frames() const { return frames_; }
  // The copies a pass of these segments would bin and store (the memory plan's measure).
  struct CopyCounts {
    uint64_t binned = 0, stored = 0;
  };
  CopyCounts count_copies(SegmentSpan segs) const;

 private:
  Estimator& backend_;
  DiscClips clips_;
  std::vector<float3> tri_normals_;
  DiscSetup setup_;
  Tiles tiles_;
  BucketFrames frames_;
  CellMask mask_;
  double pair_seconds_ = 0;
  BucketStorage own_;
  BucketStorage* store_;
  EstimateOutput out_;
  // A pass, with light groups when `groups` is not null (ends: their runs of segments).
  void run_pass(SegmentSpan segs, std::span<const uint64_t> ends, VertexSums& sums, std::vector<VertexSums>* groups,
                PassCounters& counters, const std::string& label, ProgressSink progress);
};

}  // namespace tpde
