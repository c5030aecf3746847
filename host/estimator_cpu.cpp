// The CPU path: a TBB loop over vertices running the shared per-vertex estimator.
#include <tbb/parallel_for.h>

#include "estimate_vertex.h"
#include "estimator.h"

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
    tbb::parallel_for(size_t(0), n, [&](size_t v) {
      tp_estimate_vertex(uint(v), t.tile_size, t.vpos.data(), t.vnrm.data(), t.entry_start.data(),
                         t.entries.data(), b.patches.data(), b.cell_start.data(), b.ray_o.data(),
                         b.ray_d.data(), b.ray_w.data(), p.radius, p.eps, p.plucker ? 1 : 0,
                         out.sum.data(), out.hits.data(), out.cand.data());
    });
  }
};

}  // namespace

std::unique_ptr<Estimator> make_cpu_estimator() { return std::make_unique<CpuEstimator>(); }

}  // namespace tpde
