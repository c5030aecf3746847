/* The per-vertex estimator, one work item: the sum of the weights of the segments that cross the
 * vertex's disc from its front side (paper 3), over the ray buckets its tile was paired with.
 * The same function runs in a TBB loop on the CPU (host/estimator_cpu.cpp) and as the OpenCL
 * kernel (kernels/estimate.cl). Every vertex is owned by one work item and visits its buckets and
 * rays in a fixed order, so the sums need no atomics and do not depend on scheduling. */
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

/* A tile's pairing with one patch: the cell rectangle [u0, u1] x [v0, v1] covering the footprints
 * of all its vertices' discs; entry = (patch, u0 << 16 | u1, v0 << 16 | v1, unused). */
TP_FN void tp_estimate_vertex(uint v, uint tile_size, __global const float4* vpos,
                              __global const float4* vnrm, __global const uint* tile_entry_start,
                              __global const uint4* entries, __global const TpPatch* patches,
                              __global const uint* cell_start, __global const float4* ray_o,
                              __global const float4* ray_d, __global const float4* ray_w, float r,
                              float eps, int use_plucker, __global float4* out_sum,
                              __global uint* out_hits, __global uint* out_cand) {
  const float3 c = tp_make3(vpos[v].x, vpos[v].y, vpos[v].z);
  const float3 n = tp_make3(vnrm[v].x, vnrm[v].y, vnrm[v].z);
  const float r2 = r * r;
  const TpDiscTriangle tri = tp_disc_triangle(n, r);
  TpSum sum;
  for (int k = 0; k < 3; ++k) {
    sum.s[k] = 0.0f;
    sum.c[k] = 0.0f;
  }
  uint hits = 0, cand = 0;
  const uint tile = v / tile_size;
  for (uint e = tile_entry_start[tile]; e < tile_entry_start[tile + 1]; ++e) {
    const uint4 en = entries[e];
    const TpPatch p = patches[en.x];
    int u0, u1, v0, v1;
    if (!tp_patch_cells(&p, c, n, r, &u0, &u1, &v0, &v1)) continue;
    /* Clip to the tile's rectangle (the host built it as the union of these ranges). */
    int eu0 = (int)(en.y >> 16), eu1 = (int)(en.y & 0xFFFFu);
    int ev0 = (int)(en.z >> 16), ev1 = (int)(en.z & 0xFFFFu);
    u0 = u0 > eu0 ? u0 : eu0;
    u1 = u1 < eu1 ? u1 : eu1;
    v0 = v0 > ev0 ? v0 : ev0;
    v1 = v1 < ev1 ? v1 : ev1;
    for (int row = v0; row <= v1; ++row) {
      const uint base = (uint)(p.grid.z + row * p.grid.x);
      const uint first = cell_start[base + (uint)u0], last = cell_start[base + (uint)u1 + 1u];
      cand += last - first;
      for (uint i = first; i < last; ++i) {
        const float4 o4 = ray_o[i], d4 = ray_d[i];
        const float3 oc = tp_sub(tp_make3(o4.x, o4.y, o4.z), c);
        const float3 d = tp_make3(d4.x, d4.y, d4.z);
        if (use_plucker && !tp_plucker_pretest(&tri, oc, d)) continue;
        if (!tp_disc_crossing(oc, d, o4.w, n, r2, eps)) continue;
        const float4 w = ray_w[i];
        tp_sum_add(&sum, 0, w.x);
        tp_sum_add(&sum, 1, w.y);
        tp_sum_add(&sum, 2, w.z);
        ++hits;
      }
    }
  }
  float4 out;
  out.x = sum.s[0];
  out.y = sum.s[1];
  out.z = sum.s[2];
  out.w = 0.0f;
  out_sum[v] = out;
  out_hits[v] = hits;
  out_cand[v] = cand;
}

#endif
