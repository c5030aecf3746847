// The work decomposition the estimator runs on: sample vertices sorted along a Morton curve and
// cut into tiles (one OpenCL work-group each), each tile paired with the cell rectangle of every
// direction patch whose rays can reach one of its discs (the vertex-bucket pairs, paper 3.5).
#pragma once
#include <cstdint>
#include <vector>

#include <tpde/sample_mesh.h>

#include "estimate/buckets.h"

namespace tpde {

struct DiscClips;

struct Tiles {
  uint32_t tile_size = 64;
  std::vector<uint32_t> order;       // tile-order position -> sample vertex
  std::vector<float4> vpos, vnrm;    // in tile order; vpos.w: mesh id (bits), vnrm.w: front free area
  std::vector<dev::uint4> vside;     // in tile order: clips, back area, TP_TWO_SIDED (estimate_vertex.h)
  std::vector<float> sectors;        // free radii of clipped discs (see disc_clip.h)
  std::vector<float4> sector_dir;    // sector mid-lines and widths
  std::vector<uint32_t> entry_start; // per tile, first entry; one extra at the end
  std::vector<dev::uint4> entries;   // (patch, u0 << 16 | u1, v0 << 16 | v1, 0)
  size_t tile_count() const { return entry_start.empty() ? 0 : entry_start.size() - 1; }
};

// Vertex order depends on the mesh only; the pairing on the buckets.
Tiles make_tiles(const SampleMesh& m, uint32_t tile_size, const DiscClips& clips);
// The pairing in one step, on built buckets.
void pair_tiles(Tiles& t, const RayBuckets& b, float radius);
// The pairing in the steps a bucket build interleaves with: entries from the patch frames and
// grids alone (before any ray is stored), marking in `mask` (when given) the cells the discs'
// footprints cover, the only ones the estimator reads (buckets.h CellSelector); and, once the rays
// are stored, dropping the entries whose cells hold none.
void pair_tiles_with_frames(Tiles& t, const RayBuckets& frames, float radius, CellMask* mask);
void drop_empty_entries(Tiles& t, const RayBuckets& b);

}  // namespace tpde
