/* The per-vertex estimator: the sum of the weights of the segments that cross a vertex's disc from
 * its front side (paper 3), over the ray buckets its tile was paired with. The same functions run
 * in a TBB loop on the CPU (host/estimator_cpu.cpp) and in the OpenCL kernel (kernels/estimate.cl).
 * Every vertex is owned by one work item and visits its entries and rays in a fixed order, so the
 * sums need no atomics and do not depend on scheduling. Both back ends walk a tile's vertices
 * entry by entry, so that the rays of an entry are loaded once and reused from cache by the
 * whole tile. */
#ifndef TPDE_ESTIMATE_VERTEX_H
#define TPDE_ESTIMATE_VERTEX_H
#ifndef TPDE_EMBEDDED
#include "disc_math.h"
#endif

TP_NAMESPACE_BEGIN

/* Compensated (Kahan) float accumulation: three channels of a vertex's sum. */
typedef struct {
  float s[3];
  float c[3];
} TpSum;

TP_FN void tp_sum_add(TpSum* a, int k, float x) {
  float y = x - a->c[k];
  float t = a->s[k] + y;
  a->c[k] = (t - a->s[k]) - y;
  a->s[k] = t;
}

/* Corrections and switches, as bits of TpEstimateParams.flags. */
#define TP_CONCAVE_FIX 1u  /* paper 3.6.1: same-mesh first hits count up to the second hit */
#define TP_BOUNDARY_FIX 2u /* paper 3.6.2: divide by the part of the disc the origin can reach */
#define TP_PLUCKER 4u      /* run the Plücker pre-test before the exact disc test */
#define TP_NO_CLIP 0xFFFFFFFFu

/* The estimator's scalar settings: passed by value to the kernel and by pointer to the shared
 * functions. Its layout is part of the host/device ABI: tp_abi_layout() lists it, and the host
 * compares its own list with the device's before the first launch (host/estimate/estimator_cl.cpp). */
typedef struct {
  float r;            /* disc radius */
  float eps;          /* plane tolerance, see disc_math.h */
  uint flags;         /* TP_CONCAVE_FIX | TP_BOUNDARY_FIX | TP_PLUCKER */
  uint channels;      /* power floats per ray: 3 (RGB) or 1 (grey scenes) */
  uint vertex_count;  /* vertices in tile order; the last tile may be partial */
  uint tile_size;     /* vertices per tile = work-group size */
  uint pad0, pad1;
} TpEstimateParams;

/* The bucketed rays of a pass (host/estimate/buckets.h): ray_o = (origin, t1), ray_d = (direction,
 * t2), ray_n = (origin plane normal along the ray, first-hit mesh bits), ray_w: `channels` floats
 * of power per ray. */
typedef struct {
  TP_GLOBAL const TpPatch* patches;
  TP_GLOBAL const uint* cell_start;
  TP_GLOBAL const float4* o;
  TP_GLOBAL const float4* d;
  TP_GLOBAL const float4* n;
  TP_GLOBAL const float* w;
} TpRays;

/* The free regions of clipped discs (host/estimate/disc_clip.h): TP_SECTORS radii per clipped
 * vertex, and the sectors' mid-lines and widths. */
typedef struct {
  TP_GLOBAL const float* radii;
  TP_GLOBAL const float4* dir;
} TpSectors;

/* Where tp_vertex_end writes a vertex's results (indexed by tile-order position). */
typedef struct {
  TP_GLOBAL float4* sum;
  TP_GLOBAL uint* hits;
  TP_GLOBAL uint* cand;
  TP_GLOBAL uint* corrected;
} TpOutputs;

/* The ABI check: sizes and field offsets of the structs that cross from host to device, in a
 * fixed order. Both compilations run this same function; the lists must be equal. */
#define TP_ABI_WORDS 16
TP_FN void tp_abi_layout(uint* out) {
  TpEstimateParams p;
  TpPatch q;
  out[0] = (uint)sizeof(TpEstimateParams);
  out[1] = (uint)((char*)&p.eps - (char*)&p);
  out[2] = (uint)((char*)&p.flags - (char*)&p);
  out[3] = (uint)((char*)&p.channels - (char*)&p);
  out[4] = (uint)((char*)&p.vertex_count - (char*)&p);
  out[5] = (uint)((char*)&p.tile_size - (char*)&p);
  out[6] = (uint)sizeof(TpPatch);
  out[7] = (uint)((char*)&q.U - (char*)&q);
  out[8] = (uint)((char*)&q.V - (char*)&q);
  out[9] = (uint)((char*)&q.G - (char*)&q);
  out[10] = (uint)((char*)&q.Z - (char*)&q);
  out[11] = (uint)((char*)&q.grid - (char*)&q);
  out[12] = (uint)sizeof(float4);
  out[13] = (uint)sizeof(uint4);
  out[14] = (uint)sizeof(int4);
  out[15] = 0x7064u; /* "tp": a marker, so an unwritten buffer never passes */
}

/* One sample vertex's running state: its disc, its free region and its sums.
 * vpos.w carries the vertex's mesh id (bits), vnrm.w the area of its free region; clip is the
 * offset of its TP_SECTORS free radii in the sector table, or TP_NO_CLIP for a whole disc. */
typedef struct {
  float3 c, n, u, v;
  TpDiscTriangle tri;
  TpSum sum;
  uint hits, cand, corrected, mesh, clip;
  float area, rmax;
} TpVertexState;

TP_FN void tp_vertex_begin(TpVertexState* s, float4 pos, float4 nrm, uint clip, const TpSectors* sec,
                           const TpEstimateParams* prm) {
  const float r = prm->r;
  s->c = tp_make3(pos.x, pos.y, pos.z);
  s->n = tp_make3(nrm.x, nrm.y, nrm.z);
  tp_basis(s->n, &s->u, &s->v);
  s->tri = tp_disc_triangle(s->n, r);
  for (int k = 0; k < 3; ++k) {
    s->sum.s[k] = 0.0f;
    s->sum.c[k] = 0.0f;
  }
  s->hits = 0;
  s->cand = 0;
  s->corrected = 0;
  s->mesh = tp_as_uint(pos.w);
  s->area = nrm.w;
  s->clip = clip;
  s->rmax = r;
  if (clip != TP_NO_CLIP) {
    float m = 0.0f;
    for (int k = 0; k < TP_SECTORS; ++k) m = tp_fmax(m, sec->radii[clip + (uint)k]);
    s->rmax = m;
  }
}

/* The area of the vertex's free region on the positive side of the origin plane of a segment
 * (unit normal no, oriented along the segment), for the boundary correction; -1 when the plane
 * does not cut the free region (it is parallel to the disc, or passes farther than the free
 * region's largest radius from the centre, or there is none: a segment from a distant light has
 * a zero origin normal): the segment then takes the plain disc area, with no area computed. */
TP_FN float tp_reachable_area(const TpVertexState* s, float3 oc, float3 no, float r, const TpSectors* sec) {
  const float sc = -tp_dot(oc, no); /* height of the disc centre over the origin plane */
  const float nn = tp_dot(no, s->n);
  const float3 g = tp_sub(no, tp_scale(s->n, nn));
  const float gl = tp_sqrt(tp_dot(g, g));
  if (!(gl > 1e-4f)) return -1.0f; /* planes (nearly) parallel: the plane does not cut the disc */
  const float delta = sc / gl;
  if (delta >= s->rmax) return -1.0f;
  if (s->clip == TP_NO_CLIP) return tp_disc_part_area(r, delta);
  float area = 0.0f;
  for (int k = 0; k < TP_SECTORS; ++k) {
    const float4 sd = sec->dir[k];
    const float rho = sec->radii[s->clip + (uint)k];
    const float a = tp_dot(tp_add(tp_scale(s->u, sd.x), tp_scale(s->v, sd.y)), no);
    float lo = 0.0f, hi = rho;
    if (a > 0.0f) {
      lo = tp_fmax(0.0f, -sc / a);
    } else if (a < 0.0f) {
      float t = -sc / a;
      hi = t < hi ? t : hi;
    } else if (!(sc > 0.0f)) {
      hi = 0.0f;
    }
    if (hi > lo) area += 0.5f * (hi * hi - lo * lo) * sd.z;
  }
  return area;
}

/* One vertex against one of its tile's entries. An entry pairs the tile with a patch: the cell
 * rectangle covering the footprints of all the tile's discs, packed as
 * (patch, u0 << 16 | u1, v0 << 16 | v1, unused). The vertex clips it to its own footprint, then
 * runs the Plücker pre-test and the exact test on every ray of the covered cells, and applies
 * the corrections. Callers visit a vertex's entries in their stored order, so its sum is the same
 * on every back end. A one-channel (grey) ray sums into the first channel only. */
TP_FN void tp_vertex_entry(TpVertexState* s, uint4 en, const TpRays* rays, const TpSectors* sec,
                           const TpEstimateParams* prm) {
  const float r = prm->r, eps = prm->eps;
  const uint flags = prm->flags, channels = prm->channels;
  const int use_plucker = (flags & TP_PLUCKER) != 0u;
  TP_GLOBAL const uint* cell_start = rays->cell_start;
  TP_GLOBAL const float4* ray_o = rays->o;
  TP_GLOBAL const float4* ray_d = rays->d;
  TP_GLOBAL const float4* ray_n = rays->n;
  TP_GLOBAL const float* ray_w = rays->w;
  TP_GLOBAL const float* sectors = sec->radii;
  const TpPatch p = rays->patches[en.x];
  int u0, u1, v0, v1;
  if (!tp_patch_cells(&p, s->c, s->n, r, &u0, &u1, &v0, &v1)) return;
  const int eu0 = (int)(en.y >> 16), eu1 = (int)(en.y & 0xFFFFu);
  const int ev0 = (int)(en.z >> 16), ev1 = (int)(en.z & 0xFFFFu);
  u0 = u0 > eu0 ? u0 : eu0;
  u1 = u1 < eu1 ? u1 : eu1;
  v0 = v0 > ev0 ? v0 : ev0;
  v1 = v1 < ev1 ? v1 : ev1;
  const float r2 = r * r;
  /* The hot loop works on local copies of the vertex's disc and sums: through the state pointer,
   * every store to the sums would make the compiler reload the disc after it (it cannot tell the
   * state from the ray arrays), and PoCL keeps the state in per-work-item memory. */
  const float3 c = s->c, n = s->n;
  const TpDiscTriangle tri = s->tri;
  const uint mesh = s->mesh, clip = s->clip;
  TpSum sum = s->sum;
  uint hits = s->hits, cand = s->cand, corrected = s->corrected;
  for (int row = v0; row <= v1; ++row) {
    const uint base = (uint)(p.grid.z + row * p.grid.x);
    const uint first = cell_start[base + (uint)u0], last = cell_start[base + (uint)u1 + 1u];
    cand += last > first ? last - first : 0u;
    for (uint i = first; i < last; ++i) {
      const float4 o4 = ray_o[i], d4 = ray_d[i];
      const float3 oc = tp_sub(tp_make3(o4.x, o4.y, o4.z), c);
      const float3 d = tp_make3(d4.x, d4.y, d4.z);
      if (use_plucker && !tp_plucker_pretest(&tri, oc, d)) continue;
      float t_end = o4.w;
      if ((flags & TP_CONCAVE_FIX) && tp_as_uint(ray_n[i].w) == mesh) t_end = d4.w;
      float3 q;
      if (!tp_disc_crossing_at(oc, d, t_end, n, r2, eps, &q)) continue;
      if (clip != TP_NO_CLIP) { /* crossing in the part of the disc hidden behind a crease */
        const float rho = sectors[clip + (uint)tp_sector(tp_dot(q, s->u), tp_dot(q, s->v))];
        if (!(tp_dot(q, q) < rho * rho)) continue;
      }
      float f = 1.0f;
      if (flags & TP_BOUNDARY_FIX) {
        const float4 n4 = ray_n[i];
        const float a = tp_reachable_area(s, oc, tp_make3(n4.x, n4.y, n4.z), r, sec);
        if (a >= 0.0f) {
          f = s->area / tp_fmax(a, 1e-3f * s->area);
          ++corrected;
        }
      }
      for (uint k = 0; k < channels; ++k) tp_sum_add(&sum, (int)k, ray_w[i * channels + k] * f);
      ++hits;
    }
  }
  s->sum = sum;
  s->hits = hits;
  s->cand = cand;
  s->corrected = corrected;
}

/* Writes the vertex's sums (a one-channel sum goes to all three), its crossings, the segments it
 * tested and the crossings that took the boundary correction's computed area. */
TP_FN void tp_vertex_end(const TpVertexState* s, uint v, uint channels, const TpOutputs* out) {
  out->sum[v] = tp_make4(s->sum.s[0], channels == 1u ? s->sum.s[0] : s->sum.s[1],
                        channels == 1u ? s->sum.s[0] : s->sum.s[2], 0.0f);
  out->hits[v] = s->hits;
  out->cand[v] = s->cand;
  out->corrected[v] = s->corrected;
}

TP_NAMESPACE_END
#endif
