// The CPU path: a TBB loop over tiles; within a tile, entry by entry over its vertices, running
// the shared per-vertex functions (the same order of work per vertex as the OpenCL kernel).
#include <tbb/parallel_for.h>

#include <algorithm>
#include <vector>

#include "common/progress.h"
#include "estimate/estimator.h"

#include <tpde/devices.h>

namespace tpde {
using namespace dev;
namespace {

class CpuEstimator final : public Estimator {
 public:
  std::string name() const override { return "cpu"; }
  void estimate(const Tiles& t, const RayBuckets& b, const EstimateParams& p, EstimateOutput& out) override {
    const size_t n = t.vpos.size();
    out.reset(n);
    const TpEstimateParams prm = device_params(p, t, b);
    const TpRays rays{b.patches.data(), b.cell_start.data(), b.ray_o.data(), b.ray_d.data(), b.ray_n.data(),
                      b.ray_w.data()};
    const TpSectors sec{t.sectors.data(), t.sector_dir.data()};
    const TpOutputs dst{out.sum.data(),  out.sum_back.data(), out.hits.data(),
                        out.hits_back.data(), out.cand.data(), out.corrected.data()};
    tbb::parallel_for(size_t(0), t.tile_count(), [&](size_t tile) {
      const size_t v0 = tile * t.tile_size, v1 = std::min(n, v0 + t.tile_size);
      std::vector<TpVertexState> s(v1 - v0);
      for (size_t v = v0; v < v1; ++v) tp_vertex_begin(&s[v - v0], t.vpos[v], t.vnrm[v], t.vside[v], &sec, &prm);
      for (uint32_t e = t.entry_start[tile]; e < t.entry_start[tile + 1]; ++e)
        for (size_t v = v0; v < v1; ++v) tp_vertex_entry(&s[v - v0], t.entries[e], &rays, &sec, &prm);
      for (size_t v = v0; v < v1; ++v) tp_vertex_end(&s[v - v0], uint(v), prm.channels, &dst);
      if (p.progress) p.progress->add(1);
    });
  }
};

}  // namespace

void EstimateOutput::reset(size_t n) {
  sum.assign(n, float4{0, 0, 0, 0});
  sum_back.assign(n, float4{0, 0, 0, 0});
  hits.assign(n, 0);
  hits_back.assign(n, 0);
  cand.assign(n, 0);
  corrected.assign(n, 0);
}

std::unique_ptr<Estimator> make_cpu_estimator() { return std::make_unique<CpuEstimator>(); }

std::unique_ptr<Estimator> make_estimator(const DeviceSpec& spec, uint64_t memory_budget) {
  if (spec.kind == DeviceSpec::Kind::Cpu || (spec.kind == DeviceSpec::Kind::Auto && !pocl_available()))
    return make_cpu_estimator();
  DeviceSpec cl = spec;
  if (cl.kind == DeviceSpec::Kind::Auto) cl.kind = DeviceSpec::Kind::Pocl;
  return make_cl_estimator(cl, memory_budget);
}

}  // namespace tpde
