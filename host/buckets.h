// Ray discretization (paper 3.5) and the work decomposition the estimator runs on:
//  - RayBuckets: the pass's segments sorted by direction patch (cube-map cells) and, within a
//    patch, by a uniform 2D grid over where their lines cross the plane through the scene centre
//    normal to the patch direction;
//  - Tiles: sample vertices grouped spatially, each tile paired with the cell rectangle of every
//    patch whose rays can reach one of its discs (the vertex-bucket pairs).
#pragma once
#include <cstdint>
#include <vector>

#include "disc_math.h"
#include "huge_alloc.h"
#include "sample_mesh.h"
#include "segment.h"

namespace tpde {

struct BucketParams {
  float radius = 0.f;      // disc radius
  float scene_radius = 1.f;
  int patches_per_face = 0;  // cube-map cells per face edge; 0 chooses from radius and ray count
  int slabs = 0;             // depth slabs per direction patch; 0 chooses
  int tile_size = 64;        // vertices per tile
  int channels = 3;          // power floats per ray: 3 (RGB), or 1 when every material is grey
  float cell_scale = 0.5f;   // grid cell side / a typical widened footprint radius (bench/buckets.sh)
};

struct RayBuckets {
  int patches_per_face = 0, slabs = 1, channels = 3;
  size_t segments = 0;  // segments binned; ray_count() counts their copies, one per slab reached
  std::vector<TpPatch> patches;
  std::vector<uint32_t, HugeAlloc<uint32_t>> cell_start;  // per cell, first ray; one extra at the end
  std::vector<float4, HugeAlloc<float4>> ray_o;  // xyz origin, w: distance to the first hit
  std::vector<float4, HugeAlloc<float4>> ray_d;  // xyz direction, w: distance to the second surface
  std::vector<float4, HugeAlloc<float4>> ray_n;  // xyz normal of the origin's plane, along the ray;
                                                 // w: first-hit mesh (bits of a uint)
  std::vector<float, HugeAlloc<float>> ray_w;    // `channels` floats of power per ray (RGB or grey)
  size_t ray_count() const { return ray_o.size(); }
  size_t bytes() const;
};

struct Tiles {
  uint32_t tile_size = 64;
  std::vector<uint32_t> order;       // tile-order position -> sample vertex
  std::vector<float4> vpos, vnrm;    // in tile order; vpos.w: mesh id (bits), vnrm.w: free area
  std::vector<uint32_t> vclip;       // in tile order: offset into sectors, or TP_NO_CLIP
  std::vector<float> sectors;        // free radii of clipped discs (see disc_clip.h)
  std::vector<float4> sector_dir;    // sector mid-lines and widths
  std::vector<uint32_t> entry_start; // per tile, first entry; one extra at the end
  std::vector<uint4> entries;        // (patch, u0 << 16 | u1, v0 << 16 | v1, 0)
  size_t tile_count() const { return entry_start.empty() ? 0 : entry_start.size() - 1; }
};

int choose_patches_per_face(float radius, float scene_radius, size_t rays);
int choose_slabs(float radius, float scene_radius);
struct DiscClips;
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
// Vertex order depends on the mesh only; the pairing on the buckets.
Tiles make_tiles(const SampleMesh& m, uint32_t tile_size, const DiscClips& clips);
void pair_tiles(Tiles& t, const RayBuckets& b, float radius);

}  // namespace tpde
