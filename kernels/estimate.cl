/* OpenCL entry points of the estimator.
 *
 * estimate: one work-group per tile, one work item per sample vertex, each running the shared
 * functions of estimate_vertex.h. The barrier after each entry keeps the group on one entry at a
 * time (the loop bounds are the tile's, the same for every work item, so the barrier is in uniform
 * control flow): the entry's rays stay in cache for the whole tile. The host matches its argument
 * list by name (host/estimate/estimator_cl.cpp checks CL_KERNEL_ARG_NAME before the first launch).
 *
 * tp_abi_probe: writes the device's view of the host/device struct layouts (tp_abi_layout), which
 * the host compares with its own. */
#ifndef TPDE_EMBEDDED
#include "estimate_vertex.h"
#endif

__kernel void estimate(TpEstimateParams params, __global const float4* vpos, __global const float4* vnrm,
                       __global const uint4* vside, __global const float* vrad, __global const float* sectors,
                       __global const float4* sector_dir, __global const uint* tile_entry_start,
                       __global const uint4* entries, __global const TpPatch* patches,
                       __global const uint* cell_start, __global const float* ray_ox,
                       __global const float* ray_oy, __global const float* ray_oz, __global const float* ray_dx,
                       __global const float* ray_dy, __global const float* ray_dz, __global const float* ray_t1,
                       __global const float* ray_t2, __global const uint* ray_mesh, __global const uint* ray_origin,
                       __global const float4* tri_n, __global const float* ray_w, __global const uint* ray_group,
                       __global float4* out_sum, __global float4* out_sum_back,
                       __global float4* out_mom_u, __global float4* out_mom_v,
                       __global float4* out_mom_u_back, __global float4* out_mom_v_back,
                       __global float4* out_sq, __global float4* out_sq_back,
                       __global uint* out_hits, __global uint* out_hits_back, __global uint* out_cand,
                       __global uint* out_corrected, __global float4* out_dir, __global float* out_gsum,
                       __global uint* out_ghits) {
  const uint tile = (uint)get_group_id(0);
  const uint v = tile * params.tile_size + (uint)get_local_id(0);
  const int active = v < params.vertex_count;
  TpRays rays;
  rays.patches = patches;
  rays.cell_start = cell_start;
  rays.ox = ray_ox;
  rays.oy = ray_oy;
  rays.oz = ray_oz;
  rays.dx = ray_dx;
  rays.dy = ray_dy;
  rays.dz = ray_dz;
  rays.t1 = ray_t1;
  rays.t2 = ray_t2;
  rays.mesh = ray_mesh;
  rays.origin = ray_origin;
  rays.tri_n = tri_n;
  rays.w = ray_w;
  rays.group = ray_group;
  TpSectors sec;
  sec.radii = sectors;
  sec.dir = sector_dir;
  TpOutputs out;
  out.sum = out_sum;
  out.sum_back = out_sum_back;
  out.mom_u = out_mom_u;
  out.mom_v = out_mom_v;
  out.mom_u_back = out_mom_u_back;
  out.mom_v_back = out_mom_v_back;
  out.sq = out_sq;
  out.sq_back = out_sq_back;
  out.hits = out_hits;
  out.hits_back = out_hits_back;
  out.cand = out_cand;
  out.corrected = out_corrected;
  out.dir = out_dir;
  out.gsum = out_gsum;
  out.ghits = out_ghits;
  TpVertexState s;
  const uint vv = active ? v : 0u;
  tp_vertex_begin(&s, vpos[vv], vnrm[vv], vside[vv], vrad[vv], &sec);
  if (active) tp_vertex_groups(&s, v, params.groups, &out);
  const uint e0 = tile_entry_start[tile], e1 = tile_entry_start[tile + 1];
  for (uint e = e0; e < e1; ++e) {
    const uint4 en = entries[e];
    if (active && tp_entry_serves(en, (uint)get_local_id(0), params.tile_size)) tp_vertex_entry(&s, en, &rays, &sec, &params);
    barrier(CLK_GLOBAL_MEM_FENCE);
  }
  if (active) tp_vertex_end(&s, v, params.channels, params.flags, &out);
}

__kernel void tp_abi_probe(__global uint* out) {
  uint w[TP_ABI_WORDS];
  tp_abi_layout(w);
  for (int k = 0; k < TP_ABI_WORDS; ++k) out[k] = w[k];
}
