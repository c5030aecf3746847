// Ray discretization (paper 3.5): the pass's segments sorted by direction patch (cube-map cells),
// within a patch by depth slab, and within a slab by a uniform 2D grid over where their lines
// cross the slab's middle plane normal to the patch direction. tiles.h pairs vertices with them.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "common/huge_alloc.h"
#include "disc_math.h"
#include "trace/segment.h"

namespace tpde {

struct BucketParams {
  float radius = 0.f;      // disc radius
  float scene_radius = 1.f;
  int patches_per_face = 0;  // cube-map cells per face edge; 0 chooses from radius and ray count
  int slabs = 0;             // depth slabs per direction patch; 0 chooses
  int channels = 3;          // power floats per ray: 3 (RGB), or 1 when every material is grey
  float cell_scale = 0.5f;   // grid cell side / a typical widened footprint radius (bench/buckets.sh)
};

// The stored copies, structure-of-arrays (kernels/estimate_vertex.h TpRays): every per-copy array
// holds ray_count() + TP_LANES entries, the last TP_LANES zero padding for vector loads.
struct RayBuckets {
  template <class T>
  using Array = std::vector<T, HugeAlloc<T>>;
  int patches_per_face = 0, slabs = 1, channels = 3;
  size_t segments = 0;  // segments binned; ray_count() counts their copies, one per slab reached
  size_t dropped = 0;   // copies not stored: their cell is read by no disc
  size_t count = 0;     // copies stored
  std::vector<dev::TpPatch> patches;
  Array<uint32_t> cell_start;                 // per cell, first copy; one extra at the end
  Array<float> ox, oy, oz, dx, dy, dz, t1, t2;  // origin, unit direction, first hit, second surface
  Array<uint32_t> mesh;                       // first-hit mesh (kNoMesh: none)
  Array<uint32_t> origin;                     // scene triangle the segment leaves
  Array<float> w;                             // `channels` floats of power per copy (RGB or grey)
  std::vector<float4> tri_n;                  // unit normal of every scene triangle
  size_t ray_count() const { return count; }
  size_t bytes() const;
};


// One bit per cell of a bucket build: the cells some disc can read (tiles.h marks them).
using CellMask = std::vector<uint64_t>;
inline bool cell_marked(const CellMask& m, uint32_t c) { return m[c >> 6] >> (c & 63) & 1u; }
inline void mark_cell(CellMask& m, uint32_t c) { m[c >> 6] |= uint64_t(1) << (c & 63); }

int choose_patches_per_face(float radius, float scene_radius, size_t rays);
int choose_slabs(float radius, float scene_radius);
// The bucket build's per-ray working arrays, kept by the caller from pass to pass.
struct BucketScratch {
  std::vector<uint32_t, HugeAlloc<uint32_t>> first, base_patch, first_slab, patch, ray, cell, dest, next;
  std::vector<float, HugeAlloc<float>> pu, pv;
  CellMask mask;
};
using CellSelector = std::function<void(const RayBuckets& frames, uint32_t cells, CellMask& mask)>;

// tri_normals: unit normal of every scene triangle (for the origin planes). The first form fills
// `out` reusing its arrays' and the scratch's memory (passes), keeping only the cells `select`
// marks (all when it is empty); the second builds afresh, keeping every cell.
void build_buckets(const Segments& segs, const std::vector<float3>& tri_normals, const BucketParams& p,
                   RayBuckets& out, BucketScratch& scratch, const CellSelector& select = {});
RayBuckets build_buckets(const Segments& segs, const std::vector<float3>& tri_normals,
                         const BucketParams& p);

}  // namespace tpde
