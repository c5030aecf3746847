// Building the direction-patch / grid buckets and pairing vertex tiles with them.
#include "buckets.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>

#include "disc_clip.h"
#include "vec.h"

namespace tpde {
namespace {

// Cube-map patch of a direction: face by the dominant axis, then an m x m grid over the face.
struct CubeCoord {
  int face;
  float a, b;  // in [-1, 1]
};

CubeCoord cube_coord(float3 d) {
  float ax = std::fabs(d.x), ay = std::fabs(d.y), az = std::fabs(d.z);
  if (ax >= ay && ax >= az) return {d.x > 0 ? 0 : 1, d.y / ax, d.z / ax};
  if (ay >= az) return {d.y > 0 ? 2 : 3, d.z / ay, d.x / ay};
  return {d.z > 0 ? 4 : 5, d.x / az, d.y / az};
}

float3 cube_dir(int face, float a, float b) {
  float s = (face & 1) ? -1.f : 1.f;
  switch (face >> 1) {
    case 0: return normalize(float3{s, a, b});
    case 1: return normalize(float3{b, s, a});
    default: return normalize(float3{a, b, s});
  }
}

int patch_of(float3 d, int m) {
  CubeCoord c = cube_coord(d);
  int i = std::clamp(int((c.a + 1.f) * 0.5f * m), 0, m - 1);
  int j = std::clamp(int((c.b + 1.f) * 0.5f * m), 0, m - 1);
  return (c.face * m + j) * m + i;
}

}  // namespace

size_t RayBuckets::bytes() const {
  return patches.size() * sizeof(TpPatch) + cell_start.size() * sizeof(uint32_t) +
         ray_o.size() * 3 * sizeof(float4) + ray_w.size() * sizeof(float);
}

int choose_patches_per_face(float radius, float scene_radius, size_t rays) {
  // Widening (R/2) tan(theta) about 1.5 radii, with theta ~ 1.1 / m the patch half-diagonal, but
  // at least ~64 rays per patch and at most 8 patches per face edge. The cap is measured
  // (bench/buckets.sh): a vertex-entry pair costs as much as ~6 candidate rays, and the fastest
  // patch count was 8-9 on the Cornell box (r/R = 0.038) and 6-8 on the throughput room
  // (r/R = 0.014), where the widening rule alone gave 26 and ran 2.3-2.5x slower.
  double x = std::max(1e-6, double(radius) / double(scene_radius));
  double by_radius = 0.36 / x;
  double by_rays = std::sqrt(double(rays) / (6.0 * 64.0));
  return int(std::clamp(std::min({by_radius, by_rays, 8.0}), 1.0, 64.0));
}

int choose_slabs(float radius, float scene_radius) {
  // Slabs about a fifth of the scene's diameter: the widening's depth term drops from up to R to
  // R/5, while a segment (a few tenths of the diameter on average) lands in two or three. With 8
  // patches per face, 5 and 8 slabs measured the same (bench/buckets.sh), 3 or fewer slower.
  (void)radius;
  (void)scene_radius;
  return 5;
}

void build_buckets(const Segments& segs, const std::vector<float3>& tri_normals, const BucketParams& bp,
                   RayBuckets& B, BucketScratch& scratch) {
  constexpr float kCellsPerRay = 8.0f;  // bounds the cell table at 32 bytes per ray
  const size_t n = segs.size();
  const int m = bp.patches_per_face > 0 ? bp.patches_per_face
                                        : choose_patches_per_face(bp.radius, bp.scene_radius, n);
  const int S = bp.slabs > 0 ? bp.slabs : choose_slabs(bp.radius, bp.scene_radius);
  B.patches_per_face = m;
  B.slabs = S;
  B.channels = bp.channels == 1 ? 1 : 3;
  const int C = B.channels;
  const int P = 6 * m * m, PS = P * S;
  B.patches.resize(PS);

  // Slab bounds along each direction: shared floats, so adjacent slabs meet exactly.
  const float R = bp.scene_radius * 1.001f, thick = 2.f * R / float(S);
  std::vector<float> bound(S + 1);
  for (int j = 0; j <= S; ++j) bound[j] = -R + thick * float(j);
  auto slab_of = [&](float z) {
    int j = std::clamp(int(std::floor((z + R) / thick)), 0, S - 1);
    while (j > 0 && z < bound[j]) --j;
    while (j < S - 1 && z >= bound[j + 1]) ++j;
    return j;
  };

  // Patch frames: representative direction at the cell centre, theta from the corners (the
  // farthest point of a spherical quadrilateral from an interior point is a vertex).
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
        for (int sl = 0; sl < S; ++sl) {
          TpPatch& p = B.patches[k * S + sl];
          p.D = float4{D.x, D.y, D.z, std::tan(theta)};
          p.U = float4{U.x, U.y, U.z, 0.f};
          p.V = float4{V.x, V.y, V.z, 0.f};
          p.G = float4{1.f, std::sin(theta), 0.f, 0.f};
          p.Z = float4{0.5f * (bound[sl] + bound[sl + 1]), sl == 0 ? -1e30f : bound[sl], sl == S - 1 ? 1e30f : bound[sl + 1], 0.f};
          p.grid = int4{1, 1, 0, 0};
        }
      }

  // Each segment goes into every slab whose discs it can reach: those overlapping its depth
  // range (up to its second hit, or where it leaves the bounding sphere), widened by r.
  // Scratch and output arrays keep their capacity from the previous pass: the memory is already
  // faulted in (a pass of the throughput room touches ~0.7 GB, at ~0.9 s per GiB even on huge pages).
  auto& first = scratch.first;
  auto& base_patch = scratch.base_patch;
  auto& first_slab = scratch.first_slab;
  first.assign(n + 1, 0);
  base_patch.resize(n);
  first_slab.resize(n);
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    const Segment& s = segs[i];
    float3 o{s.o[0], s.o[1], s.o[2]}, d{s.d[0], s.d[1], s.d[2]};
    const int k = patch_of(d, m);
    const float3 D{B.patches[k * S].D.x, B.patches[k * S].D.y, B.patches[k * S].D.z};
    float od = dot(o, d), disc = od * od - (dot(o, o) - R * R);
    float t_exit = -od + std::sqrt(std::max(0.f, disc));
    float t_end = s.t2 < kNoHit ? std::min(s.t2, t_exit) : t_exit;
    t_end = std::max(t_end, std::min(s.t1, t_exit));
    float za = dot(o, D), zb = dot(o + d * t_end, D);
    int j0 = slab_of(std::min(za, zb) - bp.radius), j1 = slab_of(std::max(za, zb) + bp.radius);
    base_patch[i] = uint32_t(k);
    first_slab[i] = uint32_t(j0);
    first[i + 1] = uint32_t(j1 - j0 + 1);
  });
  std::partial_sum(first.begin(), first.end(), first.begin());
  const size_t ni = first[n];
  auto& patch = scratch.patch;
  auto& ray = scratch.ray;
  auto& pu = scratch.pu;
  auto& pv = scratch.pv;
  patch.resize(ni), ray.resize(ni), pu.resize(ni), pv.resize(ni);
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    const Segment& s = segs[i];
    float3 o{s.o[0], s.o[1], s.o[2]}, d{s.d[0], s.d[1], s.d[2]};
    for (uint32_t q = first[i]; q < first[i + 1]; ++q) {
      const uint32_t sp = base_patch[i] * S + first_slab[i] + (q - first[i]);
      patch[q] = sp;
      ray[q] = uint32_t(i);
      tp_patch_point(&B.patches[sp], o, d, &pu[q], &pv[q]);
    }
  });
  std::vector<uint32_t> count(PS, 0);
  std::vector<float> lo_u(PS, INFINITY), hi_u(PS, -INFINITY), lo_v(PS, INFINITY), hi_v(PS, -INFINITY);
  for (size_t q = 0; q < ni; ++q) {
    const uint32_t k = patch[q];
    ++count[k];
    lo_u[k] = std::min(lo_u[k], pu[q]), hi_u[k] = std::max(hi_u[k], pu[q]);
    lo_v[k] = std::min(lo_v[k], pv[q]), hi_v[k] = std::max(hi_v[k], pv[q]);
  }

  // Grid per sub-patch: cells about half the typical widened footprint radius (cell_scale; 0.35
  // to 0.5 measured fastest, bench/buckets.sh), at most 8 per ray.
  int cells = 0;
  for (int k = 0; k < PS; ++k) {
    TpPatch& p = B.patches[k];
    if (count[k] == 0) {
      p.grid = int4{1, 1, cells, 0};
      ++cells;
      continue;
    }
    const float half = 0.5f * (bound[k % S + 1] - bound[k % S]);
    float rho = bp.radius + (0.5f * half + bp.radius) * p.D.w;
    float h = bp.cell_scale * rho;
    float eu = std::max(hi_u[k] - lo_u[k], 1e-7f * bp.scene_radius);
    float ev = std::max(hi_v[k] - lo_v[k], 1e-7f * bp.scene_radius);
    h = std::max(h, std::sqrt(eu * ev / (kCellsPerRay * count[k])));
    int nu = std::clamp(int(std::ceil(eu / h)), 1, 4096), nv = std::clamp(int(std::ceil(ev / h)), 1, 4096);
    h = std::max(eu / nu, ev / nv) * 1.0001f;
    p.U.w = lo_u[k];
    p.V.w = lo_v[k];
    p.G.x = 1.f / h;
    p.grid = int4{nu, nv, cells, 0};
    cells += nu * nv;
  }

  // Stable counting sort of the instances by cell: order within a cell follows segment order.
  auto& cell = scratch.cell;
  cell.resize(ni);
  tbb::parallel_for(size_t(0), ni, [&](size_t q) {
    const TpPatch& p = B.patches[patch[q]];
    cell[q] = tp_cell_index(&p, (pu[q] - p.U.w) * p.G.x, (pv[q] - p.V.w) * p.G.x);
  });
  B.cell_start.assign(size_t(cells) + 1, 0);
  for (size_t q = 0; q < ni; ++q) ++B.cell_start[cell[q] + 1];
  std::partial_sum(B.cell_start.begin(), B.cell_start.end(), B.cell_start.begin());
  auto& dest = scratch.dest;
  dest.resize(ni);
  {
    auto& next = scratch.next;
    next.assign(B.cell_start.begin(), B.cell_start.end() - 1);
    for (size_t q = 0; q < ni; ++q) dest[q] = next[cell[q]]++;
  }
  B.ray_o.resize(ni);
  B.ray_d.resize(ni);
  B.ray_w.resize(ni * size_t(C));
  B.ray_n.resize(ni);
  B.segments = n;
  tbb::parallel_for(size_t(0), ni, [&](size_t q) {
    const Segment& s = segs[ray[q]];
    uint32_t j = dest[q];
    B.ray_o[j] = float4{s.o[0], s.o[1], s.o[2], s.t1};
    B.ray_d[j] = float4{s.d[0], s.d[1], s.d[2], s.t2};
    for (int k = 0; k < C; ++k) B.ray_w[size_t(j) * C + k] = s.w[k];
    float3 on = tri_normals[s.origin_tri];
    if (on.x * s.d[0] + on.y * s.d[1] + on.z * s.d[2] < 0.f) on = on * -1.f;
    B.ray_n[j] = float4{on.x, on.y, on.z, std::bit_cast<float>(s.hit_mesh)};
  });
}

RayBuckets build_buckets(const Segments& segs, const std::vector<float3>& tri_normals, const BucketParams& bp) {
  RayBuckets B;
  BucketScratch scratch;
  build_buckets(segs, tri_normals, bp, B, scratch);
  return B;
}

Tiles make_tiles(const SampleMesh& m, uint32_t tile_size, const DiscClips& clips) {
  Tiles T;
  T.tile_size = std::max(1u, tile_size);
  const size_t n = m.size();
  float3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (const float3& p : m.pos) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  float ext = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, 1e-30f});
  auto spread = [](uint32_t x) {  // 10 bits -> every third bit
    uint64_t v = x & 0x3FF;
    v = (v | (v << 16)) & 0x030000FF;
    v = (v | (v << 8)) & 0x0300F00F;
    v = (v | (v << 4)) & 0x030C30C3;
    v = (v | (v << 2)) & 0x09249249;
    return v;
  };
  std::vector<std::pair<uint64_t, uint32_t>> key(n);
  for (size_t i = 0; i < n; ++i) {
    auto q = [&](float x, float l) { return uint32_t(std::clamp((x - l) / ext * 1023.f, 0.f, 1023.f)); };
    const float3& p = m.pos[i];
    key[i] = {spread(q(p.x, lo.x)) | spread(q(p.y, lo.y)) << 1 | spread(q(p.z, lo.z)) << 2, uint32_t(i)};
  }
  std::sort(key.begin(), key.end());
  T.order.resize(n);
  T.vpos.resize(n);
  T.vnrm.resize(n);
  T.vclip.resize(n);
  for (size_t i = 0; i < n; ++i) {
    uint32_t v = key[i].second;
    T.order[i] = v;
    T.vpos[i] = float4{m.pos[v].x, m.pos[v].y, m.pos[v].z, std::bit_cast<float>(m.mesh[v])};
    T.vnrm[i] = float4{m.nrm[v].x, m.nrm[v].y, m.nrm[v].z, clips.area[v]};
    T.vclip[i] = clips.offset[v];
  }
  T.sectors = clips.radii;
  if (T.sectors.empty()) T.sectors.push_back(0.f);  // never read; keeps device buffers non-empty
  T.sector_dir = sector_directions();
  return T;
}

void pair_tiles(Tiles& T, const RayBuckets& B, float radius) {
  const size_t n = T.vpos.size();
  const size_t ntiles = (n + T.tile_size - 1) / T.tile_size;
  const int S = B.slabs;
  const size_t P = B.patches.size() / size_t(S);
  std::vector<std::vector<uint4>> per(ntiles);
  tbb::parallel_for(size_t(0), ntiles, [&](size_t t) {
    const size_t first = t * T.tile_size, last = std::min(n, first + T.tile_size);
    std::vector<int> U0(S), U1(S), V0(S), V1(S);
    // The tile's cone of normals: a patch every direction of which leaves the front of every disc
    // of the tile is skipped without visiting its vertices (a flat tile skips half the patches).
    float3 axis{0, 0, 0};
    for (size_t v = first; v < last; ++v) axis = axis + float3{T.vnrm[v].x, T.vnrm[v].y, T.vnrm[v].z};
    axis = normalize(axis);
    float cos_alpha = dot(axis, axis) > 0.5f ? 1.f : -1.f;
    for (size_t v = first; v < last; ++v)
      cos_alpha = std::min(cos_alpha, dot(axis, float3{T.vnrm[v].x, T.vnrm[v].y, T.vnrm[v].z}));
    const float alpha = cos_alpha > 0.f ? std::acos(std::min(1.f, cos_alpha)) * 1.001f + 1e-4f : 4.f;
    for (size_t k = 0; k < P; ++k) {
      const TpPatch& p0 = B.patches[k * S];
      const float3 D{p0.D.x, p0.D.y, p0.D.z};
      const float theta = std::atan(p0.D.w);
      if (theta + alpha < 1.5f && dot(D, axis) > std::sin(theta + alpha) + 1e-4f) continue;
      std::fill(U0.begin(), U0.end(), 1 << 30), std::fill(U1.begin(), U1.end(), -1);
      std::fill(V0.begin(), V0.end(), 1 << 30), std::fill(V1.begin(), V1.end(), -1);
      for (size_t v = first; v < last; ++v) {
        float3 c{T.vpos[v].x, T.vpos[v].y, T.vpos[v].z}, nn{T.vnrm[v].x, T.vnrm[v].y, T.vnrm[v].z};
        // The one slab whose sub-patch serves this disc (the same test as tp_patch_cells).
        const float cd = tp_dot(c, D);
        int j = 0;
        while (j < S && !(cd >= B.patches[k * S + j].Z.y && cd < B.patches[k * S + j].Z.z)) ++j;
        if (j == S) continue;
        int u0, u1, v0, v1;
        if (!tp_patch_cells(&B.patches[k * S + j], c, nn, radius, &u0, &u1, &v0, &v1)) continue;
        U0[j] = std::min(U0[j], u0), U1[j] = std::max(U1[j], u1), V0[j] = std::min(V0[j], v0), V1[j] = std::max(V1[j], v1);
      }
      for (int j = 0; j < S; ++j) {
        if (U1[j] < 0) continue;
        const TpPatch& p = B.patches[k * S + j];
        // Skip the pair when no ray lies in the rectangle: an empty entry would still cost every
        // vertex of the tile a footprint computation.
        bool any = false;
        for (int row = V0[j]; row <= V1[j] && !any; ++row) {
          const uint32_t base = uint32_t(p.grid.z) + uint32_t(row) * uint32_t(p.grid.x);
          any = B.cell_start[base + uint32_t(U1[j]) + 1] > B.cell_start[base + uint32_t(U0[j])];
        }
        if (!any) continue;
        per[t].push_back(uint4{uint32_t(k * S + j), uint32_t(U0[j]) << 16 | uint32_t(U1[j]),
                               uint32_t(V0[j]) << 16 | uint32_t(V1[j]), 0u});
      }
    }
  });
  T.entry_start.assign(ntiles + 1, 0);
  for (size_t t = 0; t < ntiles; ++t) T.entry_start[t + 1] = T.entry_start[t] + uint32_t(per[t].size());
  T.entries.resize(T.entry_start[ntiles]);
  for (size_t t = 0; t < ntiles; ++t) std::copy(per[t].begin(), per[t].end(), T.entries.begin() + T.entry_start[t]);
}

}  // namespace tpde
