/* OpenCL entry point of the estimator: one work-group per tile, one work item per sample vertex,
 * each running the shared functions of estimate_vertex.h. The barrier after each entry keeps the
 * group on one entry at a time (the loop bounds are the tile's, the same for every work item, so
 * the barrier is in uniform control flow): the entry's rays stay in cache for the whole tile. */
#ifndef TPDE_EMBEDDED
#include "estimate_vertex.h"
#endif

__kernel void estimate(uint vertex_count, uint tile_size, __global const float4* vpos,
                       __global const float4* vnrm, __global const uint* vclip,
                       __global const float* sectors, __global const float4* sector_dir,
                       __global const uint* tile_entry_start, __global const uint4* entries,
                       __global const TpPatch* patches, __global const uint* cell_start,
                       __global const float4* ray_o, __global const float4* ray_d,
                       __global const float* ray_w, __global const float4* ray_n, uint channels,
                       float r, float eps, int use_plucker, uint flags, __global float4* out_sum,
                       __global uint* out_hits, __global uint* out_cand,
                       __global uint* out_corrected) {
  const uint tile = (uint)get_group_id(0);
  const uint v = tile * tile_size + (uint)get_local_id(0);
  const int active = v < vertex_count;
  TpVertexState s;
  const uint vv = active ? v : 0u;
  tp_vertex_begin(&s, vpos[vv], vnrm[vv], vclip[vv], sectors, r);
  const uint e0 = tile_entry_start[tile], e1 = tile_entry_start[tile + 1];
  for (uint e = e0; e < e1; ++e) {
    if (active)
      tp_vertex_entry(&s, entries[e], patches, cell_start, ray_o, ray_d, ray_w, ray_n, channels,
                      sectors, sector_dir, r, eps, use_plucker, flags);
    barrier(CLK_GLOBAL_MEM_FENCE);
  }
  if (active) tp_vertex_end(&s, v, channels, out_sum, out_hits, out_cand, out_corrected);
}
