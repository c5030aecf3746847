// The tiles: vertices in Morton order, cut into groups of tile_size, and their pairing with the
// buckets of a pass (for each direction patch, the cell rectangle covering the footprints of the
// tile's discs).
#include "estimate/tiles.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cassert>
#include <cmath>

#include "common/isa_clones.h"
#include "common/vec.h"
#include "estimate/disc_clip.h"
#include "estimate_vertex.h"

namespace tpde {
using namespace dev;
namespace {

// A Morton key of 10 bits per axis over the bounding box of the points.
std::vector<std::pair<uint64_t, uint32_t>> morton_keys(const std::vector<float3>& pos) {
  float3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (const float3& p : pos) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const float ext = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, 1e-30f});
  auto spread = [](uint32_t x) {  // 10 bits -> every third bit
    uint64_t v = x & 0x3FF;
    v = (v | (v << 16)) & 0x030000FF;
    v = (v | (v << 8)) & 0x0300F00F;
    v = (v | (v << 4)) & 0x030C30C3;
    v = (v | (v << 2)) & 0x09249249;
    return v;
  };
  auto q = [&](float x, float l) { return uint32_t(std::clamp((x - l) / ext * 1023.f, 0.f, 1023.f)); };
  std::vector<std::pair<uint64_t, uint32_t>> key(pos.size());
  for (size_t i = 0; i < pos.size(); ++i) {
    const float3& p = pos[i];
    key[i] = {spread(q(p.x, lo.x)) | spread(q(p.y, lo.y)) << 1 | spread(q(p.z, lo.z)) << 2, uint32_t(i)};
  }
  return key;
}

// The cone of a tile's normals: its axis and half-angle (4 when the normals span more than a
// hemisphere, so that no patch is skipped).
struct NormalCone {
  float3 axis;
  float alpha;
};

NormalCone normal_cone(const Tiles& T, size_t first, size_t last) {
  // A two-sided disc takes rays from both half-spaces: no patch can be skipped for it.
  for (size_t v = first; v < last; ++v)
    if (T.vside[v].w & TP_TWO_SIDED) return {{0, 0, 1}, 4.f};
  float3 axis{0, 0, 0};
  for (size_t v = first; v < last; ++v) axis = axis + float3{T.vnrm[v].x, T.vnrm[v].y, T.vnrm[v].z};
  axis = normalize(axis);
  float cos_alpha = dot(axis, axis) > 0.5f ? 1.f : -1.f;
  for (size_t v = first; v < last; ++v)
    cos_alpha = std::min(cos_alpha, dot(axis, float3{T.vnrm[v].x, T.vnrm[v].y, T.vnrm[v].z}));
  return {axis, cos_alpha > 0.f ? std::acos(std::min(1.f, cos_alpha)) * 1.001f + 1e-4f : 4.f};
}

// The cell rectangle of an entry: (patch, u0 << 16 | u1, v0 << 16 | v1, the vertices it serves).
struct Rect {
  int u0, u1, v0, v1;
  Rect(int a, int b, int c, int d) : u0(a), u1(b), v0(c), v1(d) {}
  explicit Rect(const uint4& e)
      : u0(int(e.y >> 16)), u1(int(e.y & 0xFFFFu)), v0(int(e.z >> 16)), v1(int(e.z & 0xFFFFu)) {}
};

// Whether any ray lies in an entry's cell rectangle: an empty entry would still cost every vertex
// of the tile a footprint computation.
bool any_ray_in(const RayBuckets& B, const uint4& e) {
  const TpPatch& p = B.patches[e.x];
  const Rect r(e);
  for (int row = r.v0; row <= r.v1; ++row) {
    const uint32_t base = uint32_t(p.grid.z) + uint32_t(row) * uint32_t(p.grid.x);
    if (B.cell_start[base + uint32_t(r.u1) + 1] > B.cell_start[base + uint32_t(r.u0)]) return true;
  }
  return false;
}

// Sets, in the build's cell mask, the cells of the footprints `fp` (each inside rectangle r of
// patch p): per row of the rectangle, where each footprint starts (+1) and ends (-1), so that a
// footprint costs two writes per row whatever its width (a tile's 64 wide discs overlap almost
// entirely, so filling each one's cells would write the same cells over and over); then one
// running sum along each row and one atomic OR per word.
// A cell is covered by at most one footprint per vertex of the tile: the counts fit int16 for
// tiles of up to 4,096 vertices (the largest --tile-size, options.cpp).
void mark_footprints(const TpPatch& p, const Rect& r, const std::vector<Rect>& fp, CellMask& mask,
                     std::vector<int16_t>& edges) {
  assert(fp.size() <= 4096);
  const int w = r.u1 - r.u0 + 1, h = r.v1 - r.v0 + 1;
  const size_t stride = size_t(w) + 1;
  edges.assign(stride * size_t(h), 0);
  for (const Rect& f : fp)
    for (int row = f.v0; row <= f.v1; ++row) {
      int16_t* e = &edges[size_t(row - r.v0) * stride];
      ++e[f.u0 - r.u0];
      --e[f.u1 - r.u0 + 1];
    }
  for (int row = 0; row < h; ++row) {
    const uint32_t base = uint32_t(p.grid.z) + uint32_t(r.v0 + row) * uint32_t(p.grid.x) + uint32_t(r.u0);
    const int16_t* e = &edges[size_t(row) * stride];
    uint64_t word = 0;
    uint32_t word_index = base >> 6;
    int covering = 0;  // footprints over cell u
    for (int u = 0; u <= w; ++u) {
      const uint32_t c = base + uint32_t(u);
      if (u == w || (c >> 6) != word_index) {
        if (word) std::atomic_ref<uint64_t>(mask[word_index]).fetch_or(word, std::memory_order_relaxed);
        if (u == w) break;
        word = 0;
        word_index = c >> 6;
      }
      covering += e[u];
      if (covering > 0) word |= uint64_t(1) << (c & 63);
    }
  }
}

// The entries of one tile: for each patch, per slab, the rectangle covering the footprints of
// the tile's discs that live in that slab, from the frames alone; and in the mask, the cells of
// the discs' own footprints: the only cells the estimator reads (each vertex clips its tile's
// rectangle to its own footprint). Its loop over the vertices and patches (tp_patch_cells, inlined)
// is the pairing's cost, so it is compiled for AVX2 too (common/isa_clones.h; mark_footprints and
// normal_cone are not inlined and stay baseline).
void tile_entries(const Tiles& T, const BucketFrames& B, size_t first, size_t last, std::vector<uint4>& out,
                  CellMask& mask) {
  isa::dispatch([&]() TPDE_ISA_BODY {
    const int S = B.slabs;
    const size_t P = B.patches.size() / size_t(S);
    std::vector<int> U0(S), U1(S), V0(S), V1(S);
    std::vector<uint32_t> serves(S);  // tp_entry_serves's bits
    const uint32_t groups = std::max(T.tile_size, 32u);
    std::vector<std::vector<Rect>> fp(S);
    std::vector<int16_t> edges;  // mark_footprints' scratch
    // A patch every direction of which leaves the front of every disc of the tile is skipped
    // without visiting its vertices (a flat tile skips half the patches).
    const NormalCone cone = normal_cone(T, first, last);
    for (size_t k = 0; k < P; ++k) {
      const TpPatch& p0 = B.patches[k * S];
      const float3 D{p0.D.x, p0.D.y, p0.D.z};
      const float theta = std::atan(p0.D.w);
      if (theta + cone.alpha < 1.5f && dot(D, cone.axis) > std::sin(theta + cone.alpha) + 1e-4f) continue;
      std::fill(U0.begin(), U0.end(), 1 << 30), std::fill(U1.begin(), U1.end(), -1);
      std::fill(V0.begin(), V0.end(), 1 << 30), std::fill(V1.begin(), V1.end(), -1);
      std::fill(serves.begin(), serves.end(), 0u);
      for (auto& f : fp) f.clear();
      for (size_t v = first; v < last; ++v) {
        float3 c{T.vpos[v].x, T.vpos[v].y, T.vpos[v].z}, nn{T.vnrm[v].x, T.vnrm[v].y, T.vnrm[v].z};
        const int j = tp_serving_slab(&B.patches[k * S], S, tp_dot(c, D));
        if (j == S) continue;
        int u0, u1, v0, v1;
        const int two_sided = (T.vside[v].w & TP_TWO_SIDED) != 0u;
        if (!tp_patch_cells(&B.patches[k * S + j], c, nn, two_sided, T.vrad[v], &u0, &u1, &v0, &v1)) continue;
        U0[j] = std::min(U0[j], u0), U1[j] = std::max(U1[j], u1), V0[j] = std::min(V0[j], v0),
        V1[j] = std::max(V1[j], v1);
        fp[j].push_back(Rect{u0, u1, v0, v1});
        serves[j] |= 1u << (uint32_t(v - first) * 32u / groups);
      }
      for (int j = 0; j < S; ++j) {
        if (U1[j] < 0) continue;
        const uint4 e{uint32_t(k * S + j), uint32_t(U0[j]) << 16 | uint32_t(U1[j]),
                      uint32_t(V0[j]) << 16 | uint32_t(V1[j]), serves[j]};
        out.push_back(e);
        mark_footprints(B.patches[k * S + j], Rect(e), fp[j], mask, edges);
      }
    }
  });
}

}  // namespace

Tiles make_tiles(const SampleMesh& m, uint32_t tile_size, const DiscClips& clips, std::vector<float> sectors) {
  Tiles T;
  T.tile_size = std::max(1u, tile_size);
  const size_t n = m.size();
  std::vector<std::pair<uint64_t, uint32_t>> key = morton_keys(m.pos);
  std::sort(key.begin(), key.end());
  T.order.resize(n);
  T.vpos.resize(n);
  T.vnrm.resize(n);
  T.vside.resize(n);
  T.vrad.resize(n);
  for (size_t i = 0; i < n; ++i) {
    uint32_t v = key[i].second;
    T.order[i] = v;
    T.vpos[i] = float4{m.pos[v].x, m.pos[v].y, m.pos[v].z, std::bit_cast<float>(m.mesh[v])};
    T.vnrm[i] = float4{m.nrm[v].x, m.nrm[v].y, m.nrm[v].z, clips.front.area[v]};
    T.vside[i] = uint4{clips.front.offset[v], clips.back.offset[v], std::bit_cast<uint32_t>(clips.back.area[v]),
                       clips.two_sided[v] ? TP_TWO_SIDED : 0u};
    T.vrad[i] = clips.radius[v];
  }
  T.sectors = std::move(sectors);
  if (T.sectors.empty()) T.sectors.push_back(0.f);  // never read; keeps device buffers non-empty
  T.sector_dir = sector_directions();
  return T;
}

void pair_tiles(Tiles& T, const BucketFrames& F, CellMask& mask) {
  const size_t n = T.vpos.size(), ntiles = T.tile_count();
  mask.assign((size_t(F.cells) + 63) / 64, 0);
  std::vector<std::vector<uint4>> per(ntiles);
  tbb::parallel_for(size_t(0), ntiles, [&](size_t t) {
    tile_entries(T, F, t * T.tile_size, std::min(n, (t + 1) * T.tile_size), per[t], mask);
  });
  T.all_entry_start.assign(ntiles + 1, 0);
  for (size_t t = 0; t < ntiles; ++t) T.all_entry_start[t + 1] = T.all_entry_start[t] + uint32_t(per[t].size());
  T.all_entries.resize(T.all_entry_start[ntiles]);
  for (size_t t = 0; t < ntiles; ++t)
    std::copy(per[t].begin(), per[t].end(), T.all_entries.begin() + T.all_entry_start[t]);
}

void drop_empty_entries(Tiles& T, const RayBuckets& B) {
  const size_t ntiles = T.tile_count();
  T.entry_start.assign(ntiles + 1, 0);
  T.entries.clear();
  for (size_t t = 0; t < ntiles; ++t) {
    T.entry_start[t] = uint32_t(T.entries.size());
    for (uint32_t e = T.all_entry_start[t]; e < T.all_entry_start[t + 1]; ++e)
      if (any_ray_in(B, T.all_entries[e])) T.entries.push_back(T.all_entries[e]);
  }
  T.entry_start[ntiles] = uint32_t(T.entries.size());
}

}  // namespace tpde
