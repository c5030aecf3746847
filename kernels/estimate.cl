/* OpenCL entry point of the estimator: one work item per sample vertex, each running the shared
 * per-vertex function of estimate_vertex.h. */
#pragma OPENCL FP_CONTRACT OFF
#ifndef TPDE_EMBEDDED
#include "estimate_vertex.h"
#endif

__kernel void estimate(uint vertex_count, uint first_vertex, uint tile_size,
                       __global const float4* vpos, __global const float4* vnrm,
                       __global const uint* tile_entry_start, __global const uint4* entries,
                       __global const TpPatch* patches, __global const uint* cell_start,
                       __global const float4* ray_o, __global const float4* ray_d,
                       __global const float4* ray_w, float r, float eps, int use_plucker,
                       __global float4* out_sum, __global uint* out_hits, __global uint* out_cand) {
  uint v = first_vertex + (uint)get_global_id(0);
  if (v >= vertex_count) return;
  tp_estimate_vertex(v, tile_size, vpos, vnrm, tile_entry_start, entries, patches, cell_start,
                     ray_o, ray_d, ray_w, r, eps, use_plucker, out_sum, out_hits, out_cand);
}
