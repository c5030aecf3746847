// The direction patches of a solve (paper 3.5) and their grids, fixed for every pass: directions
// split into the 6 M^2 cells of a cube map, each cut into depth slabs along its direction (beyond
// the paper: the widening of a footprint then grows with a slab's half-thickness, not the scene's
// radius), each sub-patch with a uniform 2D grid on its binning plane. The grids cover the
// footprints of the discs (the sample vertices), with one cell of margin: a ray whose point on the
// plane falls outside can cross no disc of that slab, so it is not stored at all. Because the
// frames depend on the discs only, the tiles are paired with them once per solve.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <tpde/types.h>

#include "disc_math.h"

namespace tpde {

struct BucketParams {
  float radius = 0.f;  // a typical disc radius (the median), for the patch count and the cells
  float scene_radius = 1.f;
  int patches_per_face = 0;  // cube-map cells per face edge; 0 chooses from radius and ray count
  int slabs = 0;             // depth slabs per direction patch; 0 chooses
  int channels = 3;          // power floats per ray: 3 (RGB), or 1 when every material is grey
  float cell_scale = 0.5f;   // grid cell width / a typical widened footprint radius (bench/buckets.sh)
  float cell_aspect = 0.f;  // grid cell height (along V) / width, at least 1; 0 chooses from the expected rays per cell
  size_t expected_rays = 0;  // segments per pass, for the patch count and the cell budget (0: unknown)
};

struct BucketFrames {
  int patches_per_face = 0, slabs = 1;
  float radius = 0.f;                 // the largest of the discs the grids were sized for
  std::vector<dev::TpPatch> patches;  // 6 patches_per_face^2 slabs sub-patches; sub-patch k * slabs + j
  uint32_t cells = 0;                 // over all grids
  float cell_aspect = 1.f;            // the cells' height / width (choose_cell_aspect)
  float R = 1.f, thick = 1.f;         // slabs: depths [-R, R] along each direction, in equal parts
  std::vector<float> bound;           // slabs + 1 bounds, shared by adjacent slabs
  // The lookups of every segment's copies, inline so that the bucket build's loops, compiled for
  // AVX2 too, compile them with it (buckets.cpp).
  int slab_of(float z) const {  // the slab holding depth z (clamped)
    int j = std::clamp(int(std::floor((z + R) / thick)), 0, slabs - 1);
    while (j > 0 && z < bound[j]) --j;
    while (j < slabs - 1 && z >= bound[j + 1]) ++j;
    return j;
  }
  // The cube-map patch of direction d: the face by the dominant axis, then the face's m x m grid.
  int patch_of(float3 d) const {
    const int m = patches_per_face;
    const float ax = std::fabs(d.x), ay = std::fabs(d.y), az = std::fabs(d.z);
    int face;
    float a, b;  // in [-1, 1]
    if (ax >= ay && ax >= az)
      face = d.x > 0 ? 0 : 1, a = d.y / ax, b = d.z / ax;
    else if (ay >= az)
      face = d.y > 0 ? 2 : 3, a = d.z / ay, b = d.x / ay;
    else
      face = d.z > 0 ? 4 : 5, a = d.x / az, b = d.y / az;
    const int i = std::clamp(int((a + 1.f) * 0.5f * m), 0, m - 1);
    const int j = std::clamp(int((b + 1.f) * 0.5f * m), 0, m - 1);
    return (face * m + j) * m + i;
  }
  // Whether grid point (u, v) of sub-patch k lies inside its grid (u, v in cells).
  bool on_grid(uint32_t k, float u, float v) const {
    const dev::TpPatch& p = patches[k];
    return u >= 0.f && v >= 0.f && u < float(p.grid.x) && v < float(p.grid.y);
  }
};

int choose_patches_per_face(float radius, float scene_radius, size_t rays);
// Depth slabs per patch unless --slabs says: about an eighth of the scene's diameter each, so the
// widening's depth term drops from up to R to R/8 while a segment (a few tenths of the diameter
// on average) lands in three or four. With 3 patches per face edge (choose_patches_per_face, which
// says what was measured) 8 run every measured scene as fast as 5 or faster, for a little more
// peak memory (12, faster on the big scenes, slows the refinement of the small ones).
constexpr int kDefaultSlabs = 8;
// Cells `aspect` times taller than wide where square ones would hold few rays: `rays_per_cell`,
// the expected copies per square cell of a pass (0: unknown, square cells).
float choose_cell_aspect(double rays_per_cell);

// The frames for discs at vpos (xyz) with normals vnrm (xyz) and radii vrad, two-sided where
// vside.w has TP_TWO_SIDED (kernels/estimate_vertex.h).
BucketFrames make_frames(const std::vector<float4>& vpos, const std::vector<float4>& vnrm,
                         const std::vector<dev::uint4>& vside, const std::vector<float>& vrad, const BucketParams& p);

}  // namespace tpde
