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

/* One sample vertex's running state: its disc and its sums. */
typedef struct {
  float3 c, n;
  TpDiscTriangle tri;
  TpSum sum;
  uint hits, cand;
} TpVertexState;

TP_FN void tp_vertex_begin(TpVertexState* s, float4 pos, float4 nrm, float r) {
  s->c = tp_make3(pos.x, pos.y, pos.z);
  s->n = tp_make3(nrm.x, nrm.y, nrm.z);
  s->tri = tp_disc_triangle(s->n, r);
  for (int k = 0; k < 3; ++k) {
    s->sum.s[k] = 0.0f;
    s->sum.c[k] = 0.0f;
  }
  s->hits = 0;
  s->cand = 0;
}

/* One vertex against one of its tile's entries. An entry pairs the tile with a patch: the cell
 * rectangle covering the footprints of all the tile's discs, packed as
 * (patch, u0 << 16 | u1, v0 << 16 | v1, unused). The vertex clips it to its own footprint, then
 * runs the Plücker pre-test and the exact test on every ray of the covered cells. Callers visit a
 * vertex's entries in their stored order, so its sum is the same on every back end. */
TP_FN void tp_vertex_entry(TpVertexState* s, uint4 en, __global const TpPatch* patches,
                           __global const uint* cell_start, __global const float4* ray_o,
                           __global const float4* ray_d, __global const float4* ray_w, float r,
                           float eps, int use_plucker) {
  const TpPatch p = patches[en.x];
  int u0, u1, v0, v1;
  if (!tp_patch_cells(&p, s->c, s->n, r, &u0, &u1, &v0, &v1)) return;
  const int eu0 = (int)(en.y >> 16), eu1 = (int)(en.y & 0xFFFFu);
  const int ev0 = (int)(en.z >> 16), ev1 = (int)(en.z & 0xFFFFu);
  u0 = u0 > eu0 ? u0 : eu0;
  u1 = u1 < eu1 ? u1 : eu1;
  v0 = v0 > ev0 ? v0 : ev0;
  v1 = v1 < ev1 ? v1 : ev1;
  const float r2 = r * r;
  for (int row = v0; row <= v1; ++row) {
    const uint base = (uint)(p.grid.z + row * p.grid.x);
    const uint first = cell_start[base + (uint)u0], last = cell_start[base + (uint)u1 + 1u];
    s->cand += last > first ? last - first : 0u;
    for (uint i = first; i < last; ++i) {
      const float4 o4 = ray_o[i], d4 = ray_d[i];
      const float3 oc = tp_sub(tp_make3(o4.x, o4.y, o4.z), s->c);
      const float3 d = tp_make3(d4.x, d4.y, d4.z);
      if (use_plucker && !tp_plucker_pretest(&s->tri, oc, d)) continue;
      if (!tp_disc_crossing(oc, d, o4.w, s->n, r2, eps)) continue;
      const float4 w = ray_w[i];
      tp_sum_add(&s->sum, 0, w.x);
      tp_sum_add(&s->sum, 1, w.y);
      tp_sum_add(&s->sum, 2, w.z);
      ++s->hits;
    }
  }
}

TP_FN void tp_vertex_end(const TpVertexState* s, uint v, __global float4* out_sum,
                         __global uint* out_hits, __global uint* out_cand) {
  float4 out;
  out.x = s->sum.s[0];
  out.y = s->sum.s[1];
  out.z = s->sum.s[2];
  out.w = 0.0f;
  out_sum[v] = out;
  out_hits[v] = s->hits;
  out_cand[v] = s->cand;
}

#endif
