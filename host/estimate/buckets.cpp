// Building a pass's buckets, as a sequence of stages: the slabs each segment reaches, its cell on
// each slab's binning plane (or none: off the grid, or no disc reads it), a stable counting sort
// of the kept copies by cell, and the gather of their ray records (structure-of-arrays).
#include "estimate/buckets.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "common/isa_clones.h"
#include "common/progress.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/vec.h"
#include "estimate_vertex.h"

namespace tpde {
using namespace dev;
namespace {

constexpr uint32_t kDropped = 0xFFFFFFFFu;

// Resizes an array whose contents are about to be overwritten. Arrays keep their capacity from
// pass to pass; when a pass needs more, the old block is freed first instead of being copied
// into the new one (resize would hold both at once: the memory plan counts each array once).
template <class V>
void refit(V& v, size_t n) {
  if (n > v.capacity()) V().swap(v);
  v.resize(n);
}

// Stage 1. Each segment goes into every slab whose discs it can reach: those overlapping its depth
// range (up to its second hit, or where it leaves the discs' bounding sphere), widened by r. The
// discs' sphere is the scene's grown by the largest radius: a disc centred near the scene's sphere
// reaches out of it, and a grazing ray can cross it well past its exit from the scene's sphere
// (up to sqrt(2 R r) farther; cut there, the copy in the disc's slab would be missing and its
// crossings lost). Fills, per segment, its patch and first slab, and
// `first` as the prefix sum of the copies. The per-segment loop (with the frames' lookups,
// inlined) is compiled for AVX2 too (common/isa_clones.h).
void slabs_of_segments(SegmentSpan segs, const BucketFrames& F, float radius, BucketScratch& sc, size_t lo, size_t hi) {
  isa::dispatch([&]() TPDE_ISA_BODY {
    const int S = F.slabs;
    const float reach = F.R + radius;  // the discs' sphere
    for (size_t i = lo; i < hi; ++i) {
      const Segment& s = segs[i];
      float3 o{s.o[0], s.o[1], s.o[2]}, d{s.d[0], s.d[1], s.d[2]};
      const int k = F.patch_of(d);
      const TpPatch& p = F.patches[size_t(k * S)];
      const float3 D{p.D.x, p.D.y, p.D.z};
      float od = dot(o, d), disc = od * od - (dot(o, o) - reach * reach);
      float t_exit = -od + std::sqrt(std::max(0.f, disc));
      float t_end = s.t2 < kNoHit ? std::min(s.t2, t_exit) : t_exit;
      t_end = std::max(t_end, std::min(s.t1, t_exit));
      float za = dot(o, D), zb = dot(o + d * t_end, D);
      int j0 = F.slab_of(std::min(za, zb) - radius), j1 = F.slab_of(std::max(za, zb) + radius);
      sc.base_patch[i] = uint32_t(k);
      sc.first_slab[i] = uint32_t(j0);
      sc.first[i + 1] = uint32_t(j1 - j0 + 1);
    }
  });
}

void assign_slabs(SegmentSpan segs, const BucketFrames& F, float radius, BucketScratch& sc) {
  const size_t n = segs.size();
  refit(sc.first, n + 1);
  sc.first[0] = 0;
  refit(sc.base_patch, n);
  refit(sc.first_slab, n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& r) {
    slabs_of_segments(segs, F, radius, sc, r.begin(), r.end());
  });
  uint64_t copies = 0;  // summed in 64 bits first: the prefix sums are 32-bit
  for (size_t i = 1; i <= n; ++i) copies += sc.first[i];
  if (copies >= UINT32_MAX)
    throw std::runtime_error("a pass of " + std::to_string(n) + " segments makes " + std::to_string(copies) +
                             " bucketed copies, more than 32-bit indices hold: use more passes");
  std::partial_sum(sc.first.begin(), sc.first.end(), sc.first.begin());
}

// Stage 2. Every copy's segment and cell within its sub-patch's grid: its line's point on the
// binning plane; kDropped off the grid (no disc of that slab can be crossed there, frames.h) or in
// a cell the mask leaves clear. Compiled for AVX2 too, as stage 1.
void cells_of_copies(SegmentSpan segs, const BucketFrames& F, const CellMask* mask, BucketScratch& sc, size_t lo,
                     size_t hi) {
  isa::dispatch([&]() TPDE_ISA_BODY {
    const uint32_t S = uint32_t(F.slabs);
    for (size_t i = lo; i < hi; ++i) {
      const Segment& s = segs[i];
      float3 o{s.o[0], s.o[1], s.o[2]}, d{s.d[0], s.d[1], s.d[2]};
      for (uint32_t q = sc.first[i]; q < sc.first[i + 1]; ++q) {
        const uint32_t k = sc.base_patch[i] * S + sc.first_slab[i] + (q - sc.first[i]);
        const TpPatch& p = F.patches[k];
        float u, v;
        tp_patch_point(&p, o, d, &u, &v);
        uint32_t c = kDropped;  // else the cell within the sub-patch's grid
        if (p.grid.w == 0 && F.on_grid(k, u, v)) {
          const uint32_t g = uint32_t(tp_cell_index(&p, u, v));
          if (!mask || cell_marked(*mask, g)) c = g - uint32_t(p.grid.z);
        }
        sc.ray[q] = uint32_t(i);
        sc.cell[q] = c;
      }
    }
  });
}

void bin_copies(SegmentSpan segs, const BucketFrames& F, const CellMask* mask, BucketScratch& sc) {
  const size_t ni = sc.first[segs.size()];
  refit(sc.ray, ni), refit(sc.cell, ni);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, segs.size()), [&](const tbb::blocked_range<size_t>& r) {
    cells_of_copies(segs, F, mask, sc, r.begin(), r.end());
  });
}

// Stage 3. A stable sort of the kept copies by cell (order within a cell follows segment order),
// in two levels so that both run in parallel and touch little memory at a time: by sub-patch
// (a histogram per chunk of copies, then each chunk scatters its copies in order), then within
// each sub-patch by cell. Gives the cell table and, for each slot, the segment it holds (dest),
// so that the gather writes every array in order and reads each segment record once.
void sort_by_cell(const BucketFrames& F, BucketScratch& sc, RayBuckets& B) {
  const size_t ni = sc.cell.size(), PS = F.patches.size();
  const uint32_t S = uint32_t(F.slabs);
  auto sub_patch = [&](size_t q) {  // from the copy's segment and its place among that segment's copies
    const uint32_t i = sc.ray[q];
    return sc.base_patch[i] * S + sc.first_slab[i] + uint32_t(q - sc.first[i]);
  };
  const size_t chunks = std::clamp<size_t>((size_t(1) << 24) / std::max<size_t>(PS, 1), 1, 64);
  const size_t per = (ni + chunks - 1) / chunks;
  std::vector<uint32_t> hist(chunks * PS, 0);
  tbb::parallel_for(size_t(0), chunks, [&](size_t t) {
    uint32_t* h = &hist[t * PS];
    for (size_t q = t * per, e = std::min(ni, (t + 1) * per); q < e; ++q)
      if (sc.cell[q] != kDropped) ++h[sub_patch(q)];
  });
  std::vector<size_t> sub_start(PS + 1, 0);  // first slot of each sub-patch
  size_t kept = 0;
  for (size_t k = 0; k < PS; ++k) {
    sub_start[k] = kept;
    for (size_t t = 0; t < chunks; ++t) {
      const uint32_t n = hist[t * PS + k];
      hist[t * PS + k] = uint32_t(kept);
      kept += n;
    }
  }
  sub_start[PS] = kept;
  B.dropped = ni - kept;
  refit(sc.part_ray, kept), refit(sc.part_cell, kept);
  tbb::parallel_for(size_t(0), chunks, [&](size_t t) {
    uint32_t* h = &hist[t * PS];
    for (size_t q = t * per, e = std::min(ni, (t + 1) * per); q < e; ++q) {
      if (sc.cell[q] == kDropped) continue;
      const uint32_t at = h[sub_patch(q)]++;
      sc.part_ray[at] = sc.ray[q];
      sc.part_cell[at] = sc.cell[q];
    }
  });
  refit(B.cell_start, size_t(F.cells) + 1);
  refit(sc.dest, kept);
  tbb::parallel_for(size_t(0), PS, [&](size_t k) {
    const TpPatch& p = F.patches[k];
    const size_t n_cells = size_t(p.grid.x) * size_t(p.grid.y), lo = sub_start[k], hi = sub_start[k + 1];
    uint32_t* start = &B.cell_start[size_t(p.grid.z)];
    std::fill(start, start + n_cells, 0u);
    for (size_t a = lo; a < hi; ++a) ++start[sc.part_cell[a]];
    uint32_t run = uint32_t(lo);
    for (size_t c = 0; c < n_cells; ++c) {
      const uint32_t n = start[c];
      start[c] = run;
      run += n;
    }
    std::vector<uint32_t> next(start, start + n_cells);
    for (size_t a = lo; a < hi; ++a) sc.dest[next[sc.part_cell[a]]++] = sc.part_ray[a];
  });
  B.cell_start[F.cells] = uint32_t(kept);
}

// Stage 4. The ray records in cell order, structure-of-arrays: origin, direction, t1, t2, the
// first-hit mesh, the origin triangle and the power channels; then TP_LANES zeros of padding.
// Slot by slot (sc.dest: the segment of each slot), so every array is written in order.
void gather_rays(SegmentSpan segs, const BucketScratch& sc, RayBuckets& B, std::span<const uint64_t> group_ends) {
  const size_t kept = B.cell_start.back(), padded = kept + TP_LANES;
  const int C = B.channels;
  for (auto* a : {&B.ox, &B.oy, &B.oz, &B.dx, &B.dy, &B.dz, &B.t1, &B.t2}) refit(*a, padded);
  refit(B.mesh, padded);
  refit(B.origin, padded);
  refit(B.w, padded * size_t(C));
  if (group_ends.empty())
    B.group = {};
  else
    refit(B.group, padded);
  B.count = kept;
  // The segments are read in cell order, at random: prefetching a few slots ahead hides the misses.
  constexpr size_t kAhead = 16;
  tbb::parallel_for(size_t(0), kept, [&](size_t j) {
    if (j + kAhead < kept) __builtin_prefetch(&segs[sc.dest[j + kAhead]]);
    const Segment& s = segs[sc.dest[j]];
    B.ox[j] = s.o[0], B.oy[j] = s.o[1], B.oz[j] = s.o[2];
    B.dx[j] = s.d[0], B.dy[j] = s.d[1], B.dz[j] = s.d[2];
    B.t1[j] = s.t1, B.t2[j] = s.t2;
    B.mesh[j] = s.hit_mesh;
    B.origin[j] = s.origin_tri;
    for (int k = 0; k < C; ++k) B.w[j * C + k] = s.w[k];
    if (!group_ends.empty())
      B.group[j] =
          uint32_t(std::upper_bound(group_ends.begin(), group_ends.end(), uint64_t(sc.dest[j])) - group_ends.begin());
  });
  for (size_t j = kept; j < padded; ++j) {
    B.ox[j] = B.oy[j] = B.oz[j] = B.dx[j] = B.dy[j] = B.dz[j] = B.t1[j] = B.t2[j] = 0.f;
    B.mesh[j] = kNoMesh;
    B.origin[j] = 0;
    for (int k = 0; k < C; ++k) B.w[j * C + k] = 0.f;
    if (!B.group.empty()) B.group[j] = 0;
  }
}

}  // namespace

size_t RayBuckets::bytes() const {
  return patches.size() * sizeof(TpPatch) + cell_start.size() * sizeof(uint32_t) +
         ox.size() * (8 * sizeof(float) + 2 * sizeof(uint32_t)) + w.size() * sizeof(float) +
         group.size() * sizeof(uint32_t) + tri_n.size() * sizeof(float4);
}

size_t BucketStorage::capacity_bytes() const {
  size_t n = 0;
  auto add = [&n](const auto& v) { n += v.capacity() * sizeof(v[0]); };
  const RayBuckets& B = buckets;
  for (const auto* a : {&B.ox, &B.oy, &B.oz, &B.dx, &B.dy, &B.dz, &B.t1, &B.t2, &B.w}) add(*a);
  for (const auto* a : {&B.cell_start, &B.mesh, &B.origin, &B.group}) add(*a);
  add(B.patches), add(B.tri_n);
  const BucketScratch& S = scratch;
  for (const auto* a : {&S.first, &S.base_patch, &S.first_slab, &S.ray, &S.cell, &S.part_ray, &S.part_cell, &S.dest})
    add(*a);
  return n;
}

void build_buckets(SegmentSpan segs, const std::vector<float3>& tri_normals, const BucketFrames& frames,
                   const CellMask* mask, int channels, RayBuckets& B, BucketScratch& scratch, Progress* progress,
                   std::span<const uint64_t> group_ends) {
  // Ray and slot indices are 32-bit (they go to the device): refuse a pass they cannot index.
  if (segs.size() >= UINT32_MAX / 4)
    throw std::runtime_error("a pass of " + std::to_string(segs.size()) +
                             " segments is more than the buckets' 32-bit "
                             "indices hold: use more passes");
  // Scratch and output arrays keep their capacity from the previous pass: the memory is already
  // faulted in (a pass of the throughput room touches ~0.7 GB, at ~0.9 s per GiB even on huge pages).
  B.patches_per_face = frames.patches_per_face;
  B.slabs = frames.slabs;
  B.channels = channels == 1 ? 1 : 3;
  B.segments = segs.size();
  B.patches = frames.patches;
  auto stage_done = [&] {
    if (progress) progress->add(1);
  };
  assign_slabs(segs, frames, frames.radius, scratch);
  stage_done();
  bin_copies(segs, frames, mask, scratch);
  stage_done();
  sort_by_cell(frames, scratch, B);
  stage_done();
  gather_rays(segs, scratch, B, group_ends);
  stage_done();
  if (B.tri_n.size() != tri_normals.size()) {
    B.tri_n.resize(tri_normals.size());
    for (size_t t = 0; t < tri_normals.size(); ++t)
      B.tri_n[t] = float4{tri_normals[t].x, tri_normals[t].y, tri_normals[t].z, 0.f};
  }
}

}  // namespace tpde
