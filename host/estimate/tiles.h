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
  std::vector<uint32_t> order;     // tile-order position -> sample vertex
  std::vector<float4> vpos, vnrm;  // in tile order; vpos.w: mesh id (bits), vnrm.w: front free area
  std::vector<dev::uint4> vside;   // in tile order: clips, back area, TP_TWO_SIDED (estimate_vertex.h)
  std::vector<float> vrad;         // in tile order: disc radius
  std::vector<float> sectors;      // free radii of clipped discs (see disc_clip.h)
  std::vector<float4> sector_dir;  // sector mid-lines and widths
  // The pairing, once per solve (pair_tiles): per tile, its entries (patch, u0 << 16 | u1,
  // v0 << 16 | v1, the bits of the vertices it serves: tp_entry_serves); and those of this pass,
  // whose cells hold rays (drop_empty_entries).
  std::vector<uint32_t> all_entry_start, entry_start;  // per tile, first entry; one extra at the end
  std::vector<dev::uint4> all_entries, entries;
  size_t tile_count() const { return (vpos.size() + tile_size - 1) / tile_size; }
};

// Vertex order depends on the mesh only; the pairing on the frames, the pass's entries on the rays.
// The tiles take the clipped sides' free radii (clips.radii) from `sectors`, moved in, because a
// copy of them is large on a big scene and made on one thread.
Tiles make_tiles(const SampleMesh& m, uint32_t tile_size, const DiscClips& clips, std::vector<float> sectors);
// Every tile's entries, from the frames alone, and in `mask` (frames.cells bits, all clear) the
// cells the discs' own footprints cover: the only cells the estimator reads.
void pair_tiles(Tiles& t, const BucketFrames& frames, CellMask& mask);
// This pass's entries: those whose cells hold rays (an empty one would still cost every vertex of
// the tile a footprint computation).
void drop_empty_entries(Tiles& t, const RayBuckets& b);

}  // namespace tpde
