// Ray discretization (paper 3.5): a pass's segments sorted by direction patch (cube-map cells),
// within a patch by depth slab, and within a slab by a uniform 2D grid over where their lines
// cross the slab's middle plane normal to the patch direction (frames.h). Only the copies in
// cells some disc reads are stored; tiles.h pairs the vertices with the cells.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "common/huge_alloc.h"
#include "disc_math.h"
#include "estimate/frames.h"
#include "trace/segment.h"

namespace tpde {

class Progress;

// The stored copies, structure-of-arrays (kernels/estimate_vertex.h TpRays): every per-copy array
// holds ray_count() + TP_LANES entries, the last TP_LANES zero padding for vector loads.
struct RayBuckets {
  template <class T>
  using Array = std::vector<T, HugeAlloc<T>>;
  int patches_per_face = 0, slabs = 1, channels = 3;
  size_t segments = 0;                          // segments binned; ray_count() counts their stored copies
  size_t dropped = 0;                           // copies not stored: off the grid, or in a cell no disc reads
  size_t count = 0;                             // copies stored
  std::vector<dev::TpPatch> patches;            // the frames' (frames.h)
  Array<uint32_t> cell_start;                   // per cell, first copy; one extra at the end
  Array<float> ox, oy, oz, dx, dy, dz, t1, t2;  // origin, unit direction, first hit, second surface
  Array<uint32_t> mesh;                         // first-hit mesh (kNoMesh: none)
  Array<uint32_t> origin;                       // scene triangle the segment leaves (kNoTri: none)
  Array<float> w;                               // `channels` floats of power per copy (RGB or grey)
  Array<uint32_t> group;                        // with light groups, each copy's (empty without)
  std::vector<float4> tri_n;                    // unit normal of every scene triangle
  size_t ray_count() const { return count; }
  size_t bytes() const;
};

// One bit per cell of the frames: the cells some disc reads (tiles.h marks them).
using CellMask = std::vector<uint64_t>;
inline bool cell_marked(const CellMask& m, uint32_t c) { return m[c >> 6] >> (c & 63) & 1u; }

// The bucket build's per-segment and per-copy working arrays, kept by the caller from pass to pass
// (dest: the segment each stored slot holds).
struct BucketScratch {
  std::vector<uint32_t, HugeAlloc<uint32_t>> first, base_patch, first_slab, ray, cell, part_ray, part_cell, dest;
};

// A pass's buckets and the build's scratch, which keep their memory from one build to the next:
// an estimator owns one, or shares one its caller keeps across estimators (the refinement's rounds,
// so that each round does not fault fresh pages in again).
struct BucketStorage {
  RayBuckets buckets;
  BucketScratch scratch;
  size_t capacity_bytes() const;  // what the arrays hold allocated
};

// The pass's copies in the frames' cells: each segment in every slab whose discs it can reach, at
// its point on that slab's binning plane; copies off the grid, or in cells `mask` does not mark
// (null: all are kept), are not stored. tri_normals: the unit normal of every scene triangle (the
// origin planes). Reuses `out`'s and the scratch's memory from pass to pass.
// `progress`, when given, advances by one for each of the four stages (slabs, binning, sorting,
// gathering). group_ends, when not empty, are the ends of the light groups' runs of segments
// (group g holds [ends[g - 1], ends[g])): each copy then records its group (RayBuckets::group).
void build_buckets(SegmentSpan segs, const std::vector<float3>& tri_normals, const BucketFrames& frames,
                   const CellMask* mask, int channels, RayBuckets& out, BucketScratch& scratch,
                   Progress* progress = nullptr, std::span<const uint64_t> group_ends = {});

}  // namespace tpde
