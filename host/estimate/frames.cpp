// Patch frames from the cube map and grids sized to the discs' footprints (see frames.h).
#include "estimate/frames.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "common/isa_clones.h"
#include "common/vec.h"
#include "estimate_vertex.h"

namespace tpde {
using namespace dev;
namespace {

float3 cube_dir(int face, float a, float b) {
  float s = (face & 1) ? -1.f : 1.f;
  switch (face >> 1) {
    case 0:
      return normalize(float3{s, a, b});
    case 1:
      return normalize(float3{b, s, a});
    default:
      return normalize(float3{a, b, s});
  }
}

// Representative direction at the cell centre, theta from the corners (the farthest point of a
// spherical quadrilateral from an interior point is a vertex); one sub-patch per slab, binning at
// the slab's middle plane. Grids are sized in size_grids.
void make_patch_frames(BucketFrames& F) {
  const int m = F.patches_per_face, S = F.slabs;
  F.patches.resize(size_t(6 * m * m * S));
  for (int face = 0; face < 6; ++face)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        const int k = (face * m + j) * m + i;
        float a0 = -1.f + 2.f * i / m, a1 = -1.f + 2.f * (i + 1) / m;
        float b0 = -1.f + 2.f * j / m, b1 = -1.f + 2.f * (j + 1) / m;
        float3 D = cube_dir(face, 0.5f * (a0 + a1), 0.5f * (b0 + b1));
        float cmin = 1.f;
        for (float a : {a0, a1})
          for (float b : {b0, b1}) cmin = std::min(cmin, dot(D, cube_dir(face, a, b)));
        float theta = std::acos(std::clamp(cmin, -1.f, 1.f)) * 1.001f + 1e-6f;
        float3 U, V;
        tp_basis(D, &U, &V);
        for (int s = 0; s < S; ++s) {
          TpPatch& p = F.patches[size_t(k * S + s)];
          p.D = float4{D.x, D.y, D.z, std::tan(theta)};
          p.U = float4{U.x, U.y, U.z, 0.f};
          p.V = float4{V.x, V.y, V.z, 0.f};
          p.G = float4{1.f, std::sin(theta), 1.f, 0.f};
          p.Z = float4{0.5f * (F.bound[s] + F.bound[s + 1]), s == 0 ? -1e30f : F.bound[s],
                       s == S - 1 ? 1e30f : F.bound[s + 1], 0.f};
          p.grid = int4{1, 1, 0, 1};
        }
      }
}

// The extent, on a sub-patch's plane axes, of the footprints of the discs it serves: the same
// footprint tp_patch_cells covers (kernels/disc_math.h), in world units.
struct Extent {
  float lu = INFINITY, hu = -INFINITY, lv = INFINITY, hv = -INFINITY;
  bool empty() const { return !(hu >= lu); }
};

// The extents of direction patch k's sub-patches (ext[k * S ..]): a footprint per vertex, compiled
// for AVX2 too (common/isa_clones.h).
void patch_extents(const BucketFrames& F, size_t k, const std::vector<float4>& vpos, const std::vector<float4>& vnrm,
                   const std::vector<uint4>& vside, const std::vector<float>& vrad, std::vector<Extent>& ext) {
  isa::dispatch([&]() TPDE_ISA_BODY {
    const int S = F.slabs;
    const TpPatch& p0 = F.patches[k * S];
    const float3 D{p0.D.x, p0.D.y, p0.D.z}, U{p0.U.x, p0.U.y, p0.U.z}, V{p0.V.x, p0.V.y, p0.V.z};
    for (size_t v = 0; v < vpos.size(); ++v) {
      const float3 c{vpos[v].x, vpos[v].y, vpos[v].z}, n{vnrm[v].x, vnrm[v].y, vnrm[v].z};
      if (tp_patch_faces_away(&p0, n, (vside[v].w & TP_TWO_SIDED) != 0u)) continue;
      const float cd = tp_dot(c, D);
      const int j = tp_serving_slab(&p0, S, cd);
      if (j == S) continue;
      const TpPatch& p = F.patches[k * S + j];
      float ru, rv;
      tp_footprint_radii(D, U, V, p.D.w, std::fabs(cd - p.Z.x), n, vrad[v], &ru, &rv);
      const float cu = tp_dot(c, U), cv = tp_dot(c, V);
      Extent& e = ext[k * S + j];
      e.lu = std::min(e.lu, cu - ru), e.hu = std::max(e.hu, cu + ru);
      e.lv = std::min(e.lv, cv - rv), e.hv = std::max(e.hv, cv + rv);
    }
  });
}

std::vector<Extent> footprint_extents(const BucketFrames& F, const std::vector<float4>& vpos,
                                      const std::vector<float4>& vnrm, const std::vector<uint4>& vside,
                                      const std::vector<float>& vrad) {
  std::vector<Extent> ext(F.patches.size());
  tbb::parallel_for(size_t(0), F.patches.size() / size_t(F.slabs),
                    [&](size_t k) { patch_extents(F, k, vpos, vnrm, vside, vrad, ext); });
  return ext;
}

// Kept copies per segment, for the expected rays per cell: 1.5-1.8 on the throughput room, Sponza
// and Sibenik, 0.9 on the Mori knob, 2-3 in the Cornell boxes (their --stats binned_rays /
// segments).
constexpr double kCopiesPerSegment = 1.5;

// A grid per sub-patch over its footprints' extent plus one cell each side: cells about half
// the typical widened footprint radius wide (cell_scale; bench/buckets.sh), at most 4096 per side,
// and over all grids at most a budget of four cells per expected ray (2^22 at least); then taller
// by choose_cell_aspect. Returns the number of cells.
uint32_t size_grids(BucketFrames& F, const std::vector<Extent>& ext, const BucketParams& bp) {
  const int S = F.slabs;
  std::vector<float> h(F.patches.size());
  for (size_t k = 0; k < F.patches.size(); ++k) {
    const float half = 0.5f * (F.bound[k % S + 1] - F.bound[k % S]);
    const float rho = bp.radius + (0.5f * half + bp.radius) * F.patches[k].D.w;
    h[k] = std::max(bp.cell_scale * rho, 1e-7f * bp.scene_radius);
  }
  // Cells of side `side` along an axis over [lo, hi], with one cell of margin each side.
  auto along = [](float lo, float hi, float side) { return double(std::ceil((hi - lo) / side)) + 2.0; };
  auto square_cells = [&](size_t k) { return along(ext[k].lu, ext[k].hu, h[k]) * along(ext[k].lv, ext[k].hv, h[k]); };
  // At most 2^30 cells: the patches' first cells are ints on the device.
  const double budget = std::min(double(1u << 30), std::max(double(1u << 22), 4.0 * double(bp.expected_rays)));
  for (int round = 0; round < 4; ++round) {
    double total = 0;
    for (size_t k = 0; k < F.patches.size(); ++k) {
      if (ext[k].empty()) continue;
      h[k] = std::max({h[k], (ext[k].hu - ext[k].lu) / 4094.f, (ext[k].hv - ext[k].lv) / 4094.f});
      total += square_cells(k);
    }
    if (total <= budget) break;
    for (float& x : h) x *= float(std::sqrt(total / budget)) * 1.01f;
  }
  double square = 0;  // cells of square grids (the budget loop's last total, unless its last round scaled h)
  for (size_t k = 0; k < F.patches.size(); ++k)
    if (!ext[k].empty()) square += square_cells(k);
  // Never below 1: shorter cells would break the per-side and total cell limits above.
  F.cell_aspect = bp.cell_aspect > 0.f
                      ? std::max(1.f, bp.cell_aspect)
                      : choose_cell_aspect(double(bp.expected_rays) * kCopiesPerSegment / std::max(square, 1.0));
  uint32_t cells = 0;
  for (size_t k = 0; k < F.patches.size(); ++k) {
    TpPatch& p = F.patches[k];
    if (ext[k].empty()) {  // no disc in this slab of this patch: nothing is stored there
      p.grid = int4{1, 1, int(cells), 1};
      ++cells;
      continue;
    }
    const float hv = h[k] * F.cell_aspect;
    const int nu = int(along(ext[k].lu, ext[k].hu, h[k])), nv = int(along(ext[k].lv, ext[k].hv, hv));
    p.U.w = ext[k].lu - h[k];
    p.V.w = ext[k].lv - hv;
    p.G.x = 1.f / h[k];
    p.G.z = 1.f / hv;
    p.grid = int4{nu, nv, int(cells), 0};
    cells += uint32_t(nu) * uint32_t(nv);
  }
  return cells;
}

}  // namespace

int choose_patches_per_face(float radius, float scene_radius, size_t rays) {
  // Widening (R/2) tan(theta) about 1.5 radii, with theta ~ 1.1 / m the patch half-diagonal, but
  // at least ~64 rays per patch and at most 3 patches per face edge. The cap is measured, because
  // the widening rule alone asks for many more patches where discs are small against the scene
  // (26 on the throughput room, r/R = 0.014), and those runs are slower. The depth term of the
  // widening goes as the slab's thickness over m (R / (S m)), and what a vertex pays per pass goes
  // as m^2 (its visits of the patches' entries, each a footprint and its rows), what a segment
  // pays as S (its copies): with 8 slabs, 3 patches widen as 5 would with 5 slabs at 2.8 times
  // fewer visits. The cap and the slab count are measured together (kDefaultSlabs;
  // docs/performance.md, Bucket parameters): 3 x 8 is faster than 5 x 5 on the big scenes and no
  // slower on the small ones, 4 patches or 2 are slower, and 12 slabs, faster on the big scenes,
  // slow the refinement of the small ones, which bins every segment again each round.
  // At least 2 by the radius: the pilot's wide discs (r/R ~ 0.2) would ask for 1, where a
  // footprint covers a third of its patch's rays, and 2 cost the pilot less CPU time.
  double x = std::max(1e-6, double(radius) / double(scene_radius));
  double by_radius = std::max(2.0, 0.36 / x);
  double by_rays = rays ? std::sqrt(double(rays) / (6.0 * 64.0)) : 64.0;
  return int(std::clamp(std::min({by_radius, by_rays, 3.0}), 1.0, 64.0));
}

float choose_cell_aspect(double rays_per_cell) {
  // A vertex's visit reads a footprint's rows, each about five cells wide, in screens of 8 rays
  // (estimate_vertex.h); where a square cell holds under one ray most rows are empty or a
  // fraction of a screen, and each row costs its two cell-table reads and a loop. Cells as tall
  // as it takes for about 4 rays each (at most 4 times their width) fill the rows; where rays are
  // dense, taller cells would only add candidates. Measured (docs/performance.md, Bucket
  // parameters): taller cells speed up a scene of sparse rays such as the throughput room and slow
  // down a dense one such as the bundled Cornell box.
  if (!(rays_per_cell > 0.0)) return 1.f;
  return float(std::clamp(4.0 / rays_per_cell, 1.0, 4.0));
}

BucketFrames make_frames(const std::vector<float4>& vpos, const std::vector<float4>& vnrm,
                         const std::vector<uint4>& vside, const std::vector<float>& vrad, const BucketParams& bp) {
  BucketFrames F;
  F.patches_per_face = bp.patches_per_face > 0 ? bp.patches_per_face
                                               : choose_patches_per_face(bp.radius, bp.scene_radius, bp.expected_rays);
  F.slabs = bp.slabs > 0 ? bp.slabs : kDefaultSlabs;
  F.radius = 0.f;
  for (float r : vrad) F.radius = std::max(F.radius, r);
  F.R = bp.scene_radius * 1.001f;
  F.thick = 2.f * F.R / float(F.slabs);
  F.bound.resize(size_t(F.slabs) + 1);
  for (int j = 0; j <= F.slabs; ++j) F.bound[size_t(j)] = -F.R + F.thick * float(j);
  make_patch_frames(F);
  F.cells = size_grids(F, footprint_extents(F, vpos, vnrm, vside, vrad), bp);
  return F;
}

}  // namespace tpde
