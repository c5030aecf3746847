// The CPU path: a TBB loop over tiles; within a tile, entry by entry over its vertices, running
// the shared per-vertex functions (the same order of work per vertex as the OpenCL kernel).
#include <tbb/parallel_for.h>

#include <algorithm>
#include <vector>

#include "estimate_vertex.h"
#include "estimator.h"
#include "progress.h"

namespace tpde {
namespace {

class CpuEstimator final : public Estimator {
 public:
  std::string name() const override { return "cpu"; }
  void estimate(const Tiles& t, const RayBuckets& b, const EstimateParams& p, EstimateOutput& out) override {
    const size_t n = t.vpos.size();
    out.sum.assign(n, float4{0, 0, 0, 0});
    out.hits.assign(n, 0);
    out.cand.assign(n, 0);
    out.corrected.assign(n, 0);
    tbb::parallel_for(size_t(0), t.tile_count(), [&](size_t tile) {
      const size_t v0 = tile * t.tile_size, v1 = std::min(n, v0 + t.tile_size);
      std::vector<TpVertexState> s(v1 - v0);
      for (size_t v = v0; v < v1; ++v)
        tp_vertex_begin(&s[v - v0], t.vpos[v], t.vnrm[v], t.vclip[v], t.sectors.data(), p.radius);
      for (uint32_t e = t.entry_start[tile]; e < t.entry_start[tile + 1]; ++e)
        for (size_t v = v0; v < v1; ++v)
          tp_vertex_entry(&s[v - v0], t.entries[e], b.patches.data(), b.cell_start.data(), b.ray_o.data(),
                          b.ray_d.data(), b.ray_w.data(), b.ray_n.data(), uint(b.channels), t.sectors.data(),
                          t.sector_dir.data(),
                          p.radius, p.eps, p.plucker ? 1 : 0, p.flags);
      for (size_t v = v0; v < v1; ++v)
        tp_vertex_end(&s[v - v0], uint(v), uint(b.channels), out.sum.data(), out.hits.data(), out.cand.data(),
                      out.corrected.data());
      if (p.progress) p.progress->add(1);
    });
  }
};

}  // namespace

std::unique_ptr<Estimator> make_cpu_estimator() { return std::make_unique<CpuEstimator>(); }

}  // namespace tpde
