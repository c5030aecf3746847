// Runs an estimator back end on given segments and sample points, the way the pipeline does,
// and returns per-vertex results in sample-mesh order; plus a random triangle-soup scene.
#pragma once
#include <random>
#include <functional>
#include <sstream>

#include "buckets.h"
#include "disc_clip.h"
#include "pipeline.h"
#include "estimator.h"
#include "oracle.h"
#include "sample_mesh.h"
#include "test_util.h"
#include "tracer.h"

namespace tpde::test {

struct PerVertex {
  std::vector<uint32_t> hits, cand;
  std::vector<std::array<double, 3>> sum;
};

// The segments of `photons` photons traced with `seed` (one pass).
inline Segments trace_photons(const Tracer& tracer, uint64_t photons, uint64_t seed = 1) {
  TraceConfig tc;
  tc.seed = seed;
  tc.count = tc.total_photons = photons;
  Segments segs;
  tracer.trace(tc, segs);
  return segs;
}

// The plain estimator (flags 0, whole discs) unless flags/clips say otherwise.
inline PerVertex run_backend(Estimator& est, const Scene& s, const SampleMesh& m, const Segments& segs,
                             float r, float eps, int patches_per_face = 0, int tile_size = 64, bool plucker = true,
                             uint32_t flags = 0, const DiscClips* clips = nullptr) {
  BucketParams bp;
  bp.radius = r;
  bp.scene_radius = s.radius;
  bp.patches_per_face = patches_per_face;
  RayBuckets b = build_buckets(segs, triangle_normals(s), bp);
  DiscClips whole = whole_discs(m, r);
  Tiles t = make_tiles(m, tile_size, clips ? *clips : whole);
  pair_tiles(t, b, r);
  EstimateOutput out;
  est.estimate(t, b, EstimateParams{r, eps, plucker, flags}, out);
  PerVertex pv;
  pv.hits.resize(m.size());
  pv.cand.resize(m.size());
  pv.sum.resize(m.size());
  for (size_t i = 0; i < m.size(); ++i) {
    uint32_t v = t.order[i];
    pv.hits[v] = out.hits[i];
    pv.cand[v] = out.cand[i];
    pv.sum[v] = {out.sum[i].x, out.sum[i].y, out.sum[i].z};
  }
  return pv;
}

// A random soup of triangles in [-1, 1]^3, some emitting, all grey-ish reflectors.
inline std::string write_soup(const std::filesystem::path& dir, int tris, unsigned seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  std::ostringstream obj, mtl;
  mtl << "newmtl lamp\nKd 0.3 0.3 0.3\nKe 2 1.5 1\nnewmtl grey\nKd 0.6 0.5 0.4\nKe 0 0 0\n";
  obj << "mtllib soup.mtl\n";
  for (int i = 0; i < tris; ++i) {
    double cx = U(g), cy = U(g), cz = U(g), s = 0.1 + 0.4 * std::fabs(U(g));
    for (int k = 0; k < 3; ++k) obj << "v " << cx + s * U(g) << " " << cy + s * U(g) << " " << cz + s * U(g) << "\n";
    obj << "g t" << i << "\nusemtl " << (i % 5 == 0 ? "lamp" : "grey") << "\nf -3 -2 -1\n";
  }
  write_file(dir / "soup.mtl", mtl.str());
  return write_file(dir / "soup.obj", obj.str());
}

// Random sample points in the box, with random normals (not on any surface: a harder test of
// the buckets than mesh vertices).
inline SampleMesh random_points(int n, unsigned seed, float extent) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<float> U(-1, 1);
  std::normal_distribution<float> N;
  SampleMesh m;
  for (int i = 0; i < n; ++i) {
    m.pos.push_back(float3{U(g) * extent, U(g) * extent, U(g) * extent});
    float3 d{N(g), N(g), N(g)};
    float l = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    m.nrm.push_back(float3{d.x / l, d.y / l, d.z / l});
    m.mesh.push_back(0);
    m.material.push_back(0);
  }
  return m;
}

inline oracle::VertexResult oracle_at(const SampleMesh& m, size_t v, const Segments& segs, double r,
                                      double eps, double tie) {
  return oracle::estimate(segs, {m.pos[v].x, m.pos[v].y, m.pos[v].z}, {m.nrm[v].x, m.nrm[v].y, m.nrm[v].z}, r,
                          eps, tie);
}

}  // namespace tpde::test
