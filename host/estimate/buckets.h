// Ray discretization (paper 3.5): the pass's segments sorted by direction patch (cube-map cells),
// within a patch by depth slab, and within a slab by a uniform 2D grid over where their lines
// cross the slab's middle plane normal to the patch direction. tiles.h pairs vertices with them.
#pragma once
#include <cstdint>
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

struct RayBuckets {
  int patches_per_face = 0, slabs = 1, channels = 3;
  size_t segments = 0;  // segments binned; ray_count() counts their copies, one per slab reached
  std::vector<dev::TpPatch> patches;
  std::vector<uint32_t, HugeAlloc<uint32_t>> cell_start;  // per cell, first ray; one extra at the end
  std::vector<float4, HugeAlloc<float4>> ray_o;  // xyz origin, w: distance to the first hit
  std::vector<float4, HugeAlloc<float4>> ray_d;  // xyz direction, w: distance to the second surface
  std::vector<float4, HugeAlloc<float4>> ray_n;  // xyz normal of the origin's plane, along the ray;
                                                 // w: first-hit mesh (bits of a uint)
  std::vector<float, HugeAlloc<float>> ray_w;    // `channels` floats of power per ray (RGB or grey)
  size_t ray_count() const { return ray_o.size(); }
  size_t bytes() const;
};


int choose_patches_per_face(float radius, float scene_radius, size_t rays);
int choose_slabs(float radius, float scene_radius);
// The bucket build's per-ray working arrays, kept by the caller from pass to pass.
struct BucketScratch {
  std::vector<uint32_t, HugeAlloc<uint32_t>> first, base_patch, first_slab, patch, ray, cell, dest, next;
  std::vector<float, HugeAlloc<float>> pu, pv;
};
// tri_normals: unit normal of every scene triangle (for the origin planes). The first form fills
// `out` reusing its arrays' and the scratch's memory (passes); the second builds afresh.
void build_buckets(const Segments& segs, const std::vector<float3>& tri_normals, const BucketParams& p,
                   RayBuckets& out, BucketScratch& scratch);
RayBuckets build_buckets(const Segments& segs, const std::vector<float3>& tri_normals,
                         const BucketParams& p);

}  // namespace tpde
