// Building the direction-patch / slab / grid buckets of a pass's segments, as a sequence of
// stages: patch frames, the slabs each segment reaches, its point on each slab's binning plane,
// the grid of each sub-patch, a stable counting sort by cell, and the gather of the ray records.
#include "estimate/buckets.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>

#include "common/vec.h"

namespace tpde {
using namespace dev;
namespace {

constexpr float kCellsPerRay = 8.0f;  // bounds the cell table at 32 bytes per ray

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

// Depth slabs along a patch direction: adjacent slabs share their bound floats, so they meet
// exactly and every disc centre belongs to one.
struct Slabs {
  int count;
  float R, thick;
  std::vector<float> bound;  // count + 1
  Slabs(int S, float scene_radius) : count(S), R(scene_radius * 1.001f), thick(2.f * R / float(S)), bound(S + 1) {
    for (int j = 0; j <= S; ++j) bound[j] = -R + thick * float(j);
  }
  int of(float z) const {
    int j = std::clamp(int(std::floor((z + R) / thick)), 0, count - 1);
    while (j > 0 && z < bound[j]) --j;
    while (j < count - 1 && z >= bound[j + 1]) ++j;
    return j;
  }
};

// Stage 1. Patch frames: representative direction at the cell centre, theta from the corners
// (the farthest point of a spherical quadrilateral from an interior point is a vertex); one
// sub-patch per slab, binning at the slab's middle plane. Grids are sized in stage 4.
void make_patch_frames(int m, const Slabs& sl, std::vector<TpPatch>& patches) {
  const int S = sl.count;
  patches.resize(size_t(6 * m * m * S));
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
          TpPatch& p = patches[size_t(k * S + s)];
          p.D = float4{D.x, D.y, D.z, std::tan(theta)};
          p.U = float4{U.x, U.y, U.z, 0.f};
          p.V = float4{V.x, V.y, V.z, 0.f};
          p.G = float4{1.f, std::sin(theta), 0.f, 0.f};
          p.Z = float4{0.5f * (sl.bound[s] + sl.bound[s + 1]), s == 0 ? -1e30f : sl.bound[s],
                       s == S - 1 ? 1e30f : sl.bound[s + 1], 0.f};
          p.grid = int4{1, 1, 0, 0};
        }
      }
}

// Stage 2. Each segment goes into every slab whose discs it can reach: those overlapping its depth
// range (up to its second hit, or where it leaves the bounding sphere), widened by r. Fills, per
// segment, its patch and first slab, and `first` as the prefix sum of the copies.
void assign_slabs(const Segments& segs, int m, const Slabs& sl, float radius, const std::vector<TpPatch>& patches,
                  BucketScratch& sc) {
  const size_t n = segs.size();
  const int S = sl.count;
  sc.first.assign(n + 1, 0);
  sc.base_patch.resize(n);
  sc.first_slab.resize(n);
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    const Segment& s = segs[i];
    float3 o{s.o[0], s.o[1], s.o[2]}, d{s.d[0], s.d[1], s.d[2]};
    const int k = patch_of(d, m);
    const float3 D{patches[size_t(k * S)].D.x, patches[size_t(k * S)].D.y, patches[size_t(k * S)].D.z};
    float od = dot(o, d), disc = od * od - (dot(o, o) - sl.R * sl.R);
    float t_exit = -od + std::sqrt(std::max(0.f, disc));
    float t_end = s.t2 < kNoHit ? std::min(s.t2, t_exit) : t_exit;
    t_end = std::max(t_end, std::min(s.t1, t_exit));
    float za = dot(o, D), zb = dot(o + d * t_end, D);
    int j0 = sl.of(std::min(za, zb) - radius), j1 = sl.of(std::max(za, zb) + radius);
    sc.base_patch[i] = uint32_t(k);
    sc.first_slab[i] = uint32_t(j0);
    sc.first[i + 1] = uint32_t(j1 - j0 + 1);
  });
  std::partial_sum(sc.first.begin(), sc.first.end(), sc.first.begin());
}

// Stage 3. Every copy's sub-patch, segment and point on the sub-patch's binning plane.
void bin_points(const Segments& segs, int S, const std::vector<TpPatch>& patches, BucketScratch& sc) {
  const size_t ni = sc.first[segs.size()];
  sc.patch.resize(ni), sc.ray.resize(ni), sc.pu.resize(ni), sc.pv.resize(ni);
  tbb::parallel_for(size_t(0), segs.size(), [&](size_t i) {
    const Segment& s = segs[i];
    float3 o{s.o[0], s.o[1], s.o[2]}, d{s.d[0], s.d[1], s.d[2]};
    for (uint32_t q = sc.first[i]; q < sc.first[i + 1]; ++q) {
      const uint32_t sp = sc.base_patch[i] * uint32_t(S) + sc.first_slab[i] + (q - sc.first[i]);
      sc.patch[q] = sp;
      sc.ray[q] = uint32_t(i);
      tp_patch_point(&patches[sp], o, d, &sc.pu[q], &sc.pv[q]);
    }
  });
}

// Stage 4. A grid per sub-patch over the extent of its points: cells about half the typical
// widened footprint radius (cell_scale; 0.35 to 0.5 measured fastest, bench/buckets.sh), at most
// kCellsPerRay per ray. Returns the number of cells.
uint32_t size_grids(const BucketScratch& sc, const Slabs& sl, const BucketParams& bp, std::vector<TpPatch>& patches) {
  const size_t PS = patches.size(), ni = sc.patch.size();
  const int S = sl.count;
  std::vector<uint32_t> count(PS, 0);
  std::vector<float> lo_u(PS, INFINITY), hi_u(PS, -INFINITY), lo_v(PS, INFINITY), hi_v(PS, -INFINITY);
  for (size_t q = 0; q < ni; ++q) {
    const uint32_t k = sc.patch[q];
    ++count[k];
    lo_u[k] = std::min(lo_u[k], sc.pu[q]), hi_u[k] = std::max(hi_u[k], sc.pu[q]);
    lo_v[k] = std::min(lo_v[k], sc.pv[q]), hi_v[k] = std::max(hi_v[k], sc.pv[q]);
  }
  uint32_t cells = 0;
  for (size_t k = 0; k < PS; ++k) {
    TpPatch& p = patches[k];
    if (count[k] == 0) {
      p.grid = int4{1, 1, int(cells), 0};
      ++cells;
      continue;
    }
    const float half = 0.5f * (sl.bound[k % S + 1] - sl.bound[k % S]);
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
    p.grid = int4{nu, nv, int(cells), 0};
    cells += uint32_t(nu * nv);
  }
  return cells;
}

// Stage 5. Stable counting sort of the copies by cell (order within a cell follows segment
// order): the cell table and each copy's destination slot.
void sort_by_cell(uint32_t cells, const std::vector<TpPatch>& patches, BucketScratch& sc, RayBuckets& B) {
  const size_t ni = sc.patch.size();
  sc.cell.resize(ni);
  tbb::parallel_for(size_t(0), ni, [&](size_t q) {
    const TpPatch& p = patches[sc.patch[q]];
    sc.cell[q] = uint32_t(tp_cell_index(&p, (sc.pu[q] - p.U.w) * p.G.x, (sc.pv[q] - p.V.w) * p.G.x));
  });
  B.cell_start.assign(size_t(cells) + 1, 0);
  for (size_t q = 0; q < ni; ++q) ++B.cell_start[sc.cell[q] + 1];
  std::partial_sum(B.cell_start.begin(), B.cell_start.end(), B.cell_start.begin());
  sc.dest.resize(ni);
  sc.next.assign(B.cell_start.begin(), B.cell_start.end() - 1);
  for (size_t q = 0; q < ni; ++q) sc.dest[q] = sc.next[sc.cell[q]]++;
}

// Stage 6. The ray records in cell order: origin and t1, direction and t2, the origin plane's
// normal (oriented along the ray) with the first-hit mesh, and the power channels.
void gather_rays(const Segments& segs, const std::vector<float3>& tri_normals, const BucketScratch& sc, RayBuckets& B) {
  const size_t ni = sc.patch.size();
  const int C = B.channels;
  B.ray_o.resize(ni);
  B.ray_d.resize(ni);
  B.ray_w.resize(ni * size_t(C));
  B.ray_n.resize(ni);
  tbb::parallel_for(size_t(0), ni, [&](size_t q) {
    const Segment& s = segs[sc.ray[q]];
    const uint32_t j = sc.dest[q];
    B.ray_o[j] = float4{s.o[0], s.o[1], s.o[2], s.t1};
    B.ray_d[j] = float4{s.d[0], s.d[1], s.d[2], s.t2};
    for (int k = 0; k < C; ++k) B.ray_w[size_t(j) * C + k] = s.w[k];
    // A segment from a distant light starts outside the scene: no origin plane can cut a disc,
    // and a zero normal tells the boundary correction so (kernels/estimate_vertex.h).
    float3 on = s.origin_tri == kNoTri ? float3{0.f, 0.f, 0.f} : tri_normals[s.origin_tri];
    if (on.x * s.d[0] + on.y * s.d[1] + on.z * s.d[2] < 0.f) on = on * -1.f;
    B.ray_n[j] = float4{on.x, on.y, on.z, std::bit_cast<float>(s.hit_mesh)};
  });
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
  // Scratch and output arrays keep their capacity from the previous pass: the memory is already
  // faulted in (a pass of the throughput room touches ~0.7 GB, at ~0.9 s per GiB even on huge pages).
  const int m = bp.patches_per_face > 0 ? bp.patches_per_face
                                        : choose_patches_per_face(bp.radius, bp.scene_radius, segs.size());
  const Slabs slabs(bp.slabs > 0 ? bp.slabs : choose_slabs(bp.radius, bp.scene_radius), bp.scene_radius);
  B.patches_per_face = m;
  B.slabs = slabs.count;
  B.channels = bp.channels == 1 ? 1 : 3;
  B.segments = segs.size();
  make_patch_frames(m, slabs, B.patches);
  assign_slabs(segs, m, slabs, bp.radius, B.patches, scratch);
  bin_points(segs, slabs.count, B.patches, scratch);
  const uint32_t cells = size_grids(scratch, slabs, bp, B.patches);
  sort_by_cell(cells, B.patches, scratch, B);
  gather_rays(segs, tri_normals, scratch, B);
}

RayBuckets build_buckets(const Segments& segs, const std::vector<float3>& tri_normals, const BucketParams& bp) {
  RayBuckets B;
  BucketScratch scratch;
  build_buckets(segs, tri_normals, bp, B, scratch);
  return B;
}

}  // namespace tpde
