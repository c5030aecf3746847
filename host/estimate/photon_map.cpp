// Photon map: impacts into a nanoflann kd-tree; one fixed-radius query per vertex, accumulating
// straight from the traversal (no result vector).
#include "estimate/photon_map.h"

#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <nanoflann.hpp>

namespace tpde {
namespace {

struct Impacts {
  std::vector<float> xyz;  // positions
  std::vector<float> dir;  // incoming directions
  std::vector<float> w;    // RGB power
  size_t kdtree_get_point_count() const { return xyz.size() / 3; }
  float kdtree_get_pt(size_t i, size_t d) const { return xyz[3 * i + d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Impacts>, Impacts, 3, uint32_t>;

// nanoflann result set that sums the impacts arriving on the front of the vertex's surface.
struct Accumulator {
  const Impacts& imp;
  float radius2, nx, ny, nz;
  bool two_sided;
  double sum[3] = {0, 0, 0}, sum_back[3] = {0, 0, 0}, sq[3] = {0, 0, 0}, sq_back[3] = {0, 0, 0};
  uint32_t hits = 0, hits_back = 0, found = 0;
  void init() {}
  void clear() {}
  size_t size() const { return found; }
  bool full() const { return true; }
  float worstDist() const { return radius2; }
  bool addPoint(float dist, uint32_t i) {
    if (!(dist < radius2)) return true;
    ++found;
    const float* d = &imp.dir[3 * i];
    const float dn = d[0] * nx + d[1] * ny + d[2] * nz;
    if (dn < 0.f) {
      for (int k = 0; k < 3; ++k) sum[k] += imp.w[3 * i + k], sq[k] += double(imp.w[3 * i + k]) * imp.w[3 * i + k];
      ++hits;
    } else if (dn > 0.f && two_sided) {
      for (int k = 0; k < 3; ++k)
        sum_back[k] += imp.w[3 * i + k], sq_back[k] += double(imp.w[3 * i + k]) * imp.w[3 * i + k];
      ++hits_back;
    }
    return true;
  }
};

}  // namespace

PhotonMapResult photon_map_estimate(SegmentSpan segs, const SampleMesh& m, float r,
                                    const std::vector<uint8_t>& two_sided) {
  return photon_map_estimate(segs, m, std::vector<float>(m.size(), r), two_sided);
}

PhotonMapResult photon_map_estimate(SegmentSpan segs, const SampleMesh& m, const std::vector<float>& radii,
                                    const std::vector<uint8_t>& two_sided) {
  using Clock = std::chrono::steady_clock;
  PhotonMapResult res;
  auto t0 = Clock::now();
  Impacts imp;
  size_t n = 0;
  for (const Segment& s : segs) n += s.hit_mesh != kNoMesh;
  imp.xyz.resize(3 * n);
  imp.dir.resize(3 * n);
  imp.w.resize(3 * n);
  size_t j = 0;
  for (const Segment& s : segs) {
    if (s.hit_mesh == kNoMesh) continue;
    for (int k = 0; k < 3; ++k) {
      imp.xyz[3 * j + k] = s.o[k] + s.t1 * s.d[k];
      imp.dir[3 * j + k] = s.d[k];
      imp.w[3 * j + k] = s.w[k];
    }
    ++j;
  }
  Tree tree(3, imp, nanoflann::KDTreeSingleIndexAdaptorParams(16));  // nanoflann 1.4 builds it here
  auto t1 = Clock::now();
  res.build_seconds = std::chrono::duration<double>(t1 - t0).count();

  res.sum.assign(m.size(), {0, 0, 0});
  res.sum_back.assign(m.size(), {0, 0, 0});
  res.sq.assign(m.size(), {0, 0, 0});
  res.sq_back.assign(m.size(), {0, 0, 0});
  res.hits.assign(m.size(), 0);
  res.hits_back.assign(m.size(), 0);
  res.cand.assign(m.size(), 0);
  tbb::parallel_for(size_t(0), m.size(), [&](size_t v) {
    Accumulator acc{imp,        radii[v] * radii[v], m.nrm[v].x,
                    m.nrm[v].y, m.nrm[v].z,          !two_sided.empty() && two_sided[v] != 0};
    const float q[3] = {m.pos[v].x, m.pos[v].y, m.pos[v].z};
    tree.radiusSearchCustomCallback(q, acc, nanoflann::SearchParams(32, 0.f, false));
    res.sum[v] = {acc.sum[0], acc.sum[1], acc.sum[2]};
    res.sum_back[v] = {acc.sum_back[0], acc.sum_back[1], acc.sum_back[2]};
    res.sq[v] = {acc.sq[0], acc.sq[1], acc.sq[2]};
    res.sq_back[v] = {acc.sq_back[0], acc.sq_back[1], acc.sq_back[2]};
    res.hits[v] = acc.hits;
    res.hits_back[v] = acc.hits_back;
    res.cand[v] = acc.found;
  });
  res.query_seconds = std::chrono::duration<double>(Clock::now() - t1).count();
  return res;
}

PhotonMapEstimator::PhotonMapEstimator(const SampleMesh& mesh, std::vector<float> radii, std::vector<uint8_t> two_sided)
    : mesh_(mesh), radius_(std::move(radii)), two_sided_(std::move(two_sided)), area_(mesh.size()) {
  for (size_t v = 0; v < mesh.size(); ++v) area_[v] = float(M_PI) * radius_[v] * radius_[v];
}

void PhotonMapEstimator::add_pass(SegmentSpan segs, VertexSums& sums, PassCounters& c, const std::string&,
                                  ProgressSink) {
  const PhotonMapResult pm = photon_map_estimate(segs, mesh_, radius_, two_sided_);
  c.bucket_seconds += pm.build_seconds;
  c.estimate_seconds += pm.query_seconds;
  for (size_t v = 0; v < mesh_.size(); ++v) {  // no first moments: the photon map fits nothing
    sums.front[v] += SideSums::pass(pm.sum[v], {}, {}, pm.sq[v], pm.hits[v]);
    sums.back[v] += SideSums::pass(pm.sum_back[v], {}, {}, pm.sq_back[v], pm.hits_back[v]);
    sums.cand[v] += pm.cand[v];
  }
}

}  // namespace tpde
