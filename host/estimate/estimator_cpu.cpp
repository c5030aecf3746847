// The CPU path: a TBB loop over tiles; within a tile, entry by entry over its vertices, running
// the shared per-vertex functions (the same order of work per vertex as the OpenCL kernel).
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <vector>

#include "common/huge_alloc.h"
#include "common/progress.h"
#include "estimate/estimator.h"

#include <tpde/devices.h>

namespace tpde {
using namespace dev;

// One tile, compiled for the baseline and for AVX2 (cpu_tiles.cpp).
void estimate_tile_baseline(const Tiles&, size_t, const TpRays&, const TpSectors&, const TpEstimateParams&,
                            const TpOutputs&);
void estimate_tile_avx2(const Tiles&, size_t, const TpRays&, const TpSectors&, const TpEstimateParams&,
                        const TpOutputs&);

namespace {

class CpuEstimator final : public Estimator {
 public:
  std::string name() const override { return "cpu"; }
  // 256, or fewer down to 64 while there would be under 8 tiles per thread.
  uint32_t preferred_tile_size(size_t vertices) const override {
    return cpu_tile_size(vertices, tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  }
  void estimate(const Tiles& t, const RayBuckets& b, const EstimateParams& p, EstimateOutput& out) override {
    out.reset(t.vpos.size(), (p.flags & TP_DIRECTIONS) != 0, p.groups);
    const TpEstimateParams prm = device_params(p, t, b);
    const TpRays rays{b.patches.data(), b.cell_start.data(), b.ox.data(),    b.oy.data(), b.oz.data(),
                      b.dx.data(),      b.dy.data(),         b.dz.data(),    b.t1.data(), b.t2.data(),
                      b.mesh.data(),    b.origin.data(),     b.tri_n.data(), b.w.data(),  b.group.data()};
    const TpSectors sec{t.sectors.data(), t.sector_dir.data()};
    const TpOutputs dst{out.sum.data(),        out.sum_back.data(),   out.mom_u.data(), out.mom_v.data(),
                        out.mom_u_back.data(), out.mom_v_back.data(), out.sq.data(),    out.sq_back.data(),
                        out.hits.data(),       out.hits_back.data(),  out.cand.data(),  out.corrected.data(),
                        out.dir.data(),        out.gsum.data(),       out.ghits.data()};
    static const auto tile_fn = __builtin_cpu_supports("avx2") ? estimate_tile_avx2 : estimate_tile_baseline;
    tbb::parallel_for(size_t(0), t.tile_count(), [&](size_t tile) {
      tile_fn(t, tile, rays, sec, prm, dst);
      if (p.progress) p.progress->add(1);
    });
  }
};

}  // namespace

void EstimateOutput::reset(size_t n, bool directions, uint32_t g) {
  for (auto* a : sums(*this)) assign_huge(*a, n, float4{0, 0, 0, 0});
  for (auto* a : counters(*this)) assign_huge(*a, n, uint32_t(0));
  if (directions)
    assign_huge(dir, 6 * n, float4{0, 0, 0, 0});
  else
    std::vector<float4>().swap(dir);
  groups = g;
  assign_huge(gsum, n * g * 2 * TP_GROUP_FLOATS, 0.f);
  assign_huge(ghits, n * g * 2, uint32_t(0));
}

EstimateOutput& EstimateOutput::operator+=(const EstimateOutput& o) {
  const auto mine = sums(*this);
  const auto theirs = sums(o);
  for (size_t a = 0; a < mine.size(); ++a)
    for (size_t v = 0; v < mine[a]->size(); ++v) {
      float4& x = (*mine[a])[v];
      const float4& y = (*theirs[a])[v];
      x.x += y.x, x.y += y.y, x.z += y.z;
    }
  const auto mc = counters(*this);
  const auto tc = counters(o);
  for (size_t a = 0; a < mc.size(); ++a)
    for (size_t v = 0; v < mc[a]->size(); ++v) (*mc[a])[v] += (*tc[a])[v];
  for (size_t v = 0; v < dir.size(); ++v) dir[v].x += o.dir[v].x, dir[v].y += o.dir[v].y, dir[v].z += o.dir[v].z;
  for (size_t k = 0; k < gsum.size(); ++k) gsum[k] += o.gsum[k];  // the sums (the compensations are not read)
  for (size_t k = 0; k < ghits.size(); ++k) ghits[k] += o.ghits[k];
  return *this;
}

SideSums EstimateOutput::side(size_t i, bool back) const {
  auto wide = [i](const std::vector<float4>& a) { return std::array<double, 3>{a[i].x, a[i].y, a[i].z}; };
  return back ? SideSums::pass(wide(sum_back), wide(mom_u_back), wide(mom_v_back), wide(sq_back), hits_back[i])
              : SideSums::pass(wide(sum), wide(mom_u), wide(mom_v), wide(sq), hits[i]);
}

DirSums EstimateOutput::dir_side(size_t i, bool back) const {
  DirSums d;
  for (size_t a = 0; a < 3; ++a) {
    const float4& x = dir[6 * i + (back ? 3 : 0) + a];
    d.m[a] = {x.x, x.y, x.z};
  }
  return d;
}

SideSums EstimateOutput::group_side(size_t i, uint32_t g, bool back, bool grey) const {
  const size_t at = (i * groups + g) * 2 + (back ? 1 : 0);
  const float* q = gsum.data() + at * TP_GROUP_FLOATS;
  std::array<double, 3> sum, sq;
  for (size_t c = 0; c < 3; ++c) {
    const size_t k = grey ? 0 : c;
    sum[c] = q[k], sq[c] = q[8 + k];
  }
  return SideSums::pass(sum, {}, {}, sq, ghits[at]);
}

std::unique_ptr<Estimator> make_cpu_estimator() { return std::make_unique<CpuEstimator>(); }

std::unique_ptr<Estimator> make_estimator(const DeviceSpec& spec, uint64_t memory_budget) {
  if (spec.kind == DeviceSpec::Kind::Cpu) return make_cpu_estimator();
  DeviceSpec cl = spec;
  if (cl.kind == DeviceSpec::Kind::Auto) {
    const AutoDevice a = choose_auto_device();
    if (!a.opencl) return make_cpu_estimator();
    cl.kind = DeviceSpec::Kind::OpenCL, cl.platform = a.platform, cl.device = a.device;
  }
  return make_cl_estimator(cl, memory_budget);
}

}  // namespace tpde
