// The CPU estimator's work on one tile: entry by entry over its vertices, the shared per-vertex
// functions of kernels/estimate_vertex.h. This file is compiled twice (CMakeLists.txt): for the
// baseline x86-64 and with AVX2, where the shared code's TP_LANES-wide vectors fill one register;
// estimator_cpu.cpp picks one at run time. TPDE_TILE_FN names this compilation's function, and
// the shared functions are static (tp_platform.h), so neither copy lends code to the other.
#include <algorithm>
#include <vector>

#include "estimate/estimator.h"

namespace tpde {
using namespace dev;

void TPDE_TILE_FN(const Tiles& t, size_t tile, const TpRays& rays, const TpSectors& sec, const TpEstimateParams& prm,
                  const TpOutputs& dst) {
  const size_t n = t.vpos.size(), v0 = tile * t.tile_size, v1 = std::min(n, v0 + t.tile_size);
  thread_local std::vector<TpVertexState> s;
  s.resize(v1 - v0);
  for (size_t v = v0; v < v1; ++v) {
    tp_vertex_begin(&s[v - v0], t.vpos[v], t.vnrm[v], t.vside[v], t.vrad[v], &sec);
    tp_vertex_groups(&s[v - v0], uint(v), prm.groups, &dst);
  }
  for (uint32_t e = t.entry_start[tile]; e < t.entry_start[tile + 1]; ++e) {
    const uint4 en = t.entries[e];
    for (size_t v = v0; v < v1; ++v)
      if (tp_entry_serves(en, uint(v - v0), t.tile_size)) tp_vertex_entry(&s[v - v0], en, &rays, &sec, &prm);
  }
  for (size_t v = v0; v < v1; ++v) tp_vertex_end(&s[v - v0], uint(v), prm.channels, prm.flags, &dst);
}

}  // namespace tpde
