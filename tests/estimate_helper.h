// Runs an estimator back end on given segments and sample points, the way the pipeline does,
// and returns per-vertex results in sample-mesh order; plus a random triangle-soup scene.
#pragma once
#include <functional>
#include <random>
#include <sstream>

#include <tpde/load.h>
#include <tpde/sample_mesh.h>
#include <tpde/solution.h>

#include "estimate/disc_clip.h"
#include "estimate/disc_estimator.h"
#include "estimate/estimator.h"
#include "test_util.h"
#include "testkit/oracle.h"
#include "trace/tracer.h"

namespace tpde::test {
using namespace tpde::dev;

struct PerVertex {
  std::vector<uint32_t> hits, hits_back, cand;
  std::vector<std::array<double, 3>> sum, sum_back, sq, sq_back;
  std::vector<std::array<double, 3>> mom_u, mom_v;  // clipped fronts: the local-linear fit's first moments
  std::vector<DirSums> dir, dir_back;               // with TP_DIRECTIONS in the flags; else empty
};

// How run_backend sets the estimator up: the plain estimator (flags 0, whole discs) by default.
struct BackendRun {
  int patches_per_face = 0, tile_size = 64;
  bool plucker = true;
  uint32_t flags = 0;                         // TP_CONCAVE_FIX | TP_BOUNDARY_FIX
  const DiscClips* clips = nullptr;           // null: whole discs
  bool two_sided = false;                     // with whole discs: estimate the back of every vertex too
  const std::vector<float>* radii = nullptr;  // with whole discs: a radius per vertex (null: r everywhere)
  BucketStorage* storage = nullptr;           // buckets shared with other estimators (null: the estimator's own)
  float cell_aspect = 0.f;                    // the cells' height / width (0: square, no expected ray count)
  int slabs = 0;                              // depth slabs per patch (0: chosen, kDefaultSlabs)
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

// One pass of the tpde estimator through `est`, as the solve runs it (DiscEstimator), with discs
// of radius r (or run.radii, r their typical size) and their plane tolerances.
inline PerVertex run_backend(Estimator& est, const Scene& s, const SampleMesh& m, const Segments& segs, float r,
                             const BackendRun& run = {}) {
  DiscSetup ds;
  ds.flags = run.flags | (run.plucker ? TP_PLUCKER : 0u);
  ds.buckets.radius = r;
  ds.buckets.scene_radius = s.radius;
  ds.buckets.patches_per_face = run.patches_per_face;
  ds.buckets.slabs = run.slabs;
  ds.buckets.cell_aspect = run.cell_aspect;
  ds.tile_size = uint32_t(run.tile_size);
  const std::vector<uint8_t> two_sided(m.size(), run.two_sided);
  DiscClips clips = run.clips   ? *run.clips
                    : run.radii ? whole_discs(m, *run.radii, two_sided)
                                : whole_discs(m, r, two_sided);
  DiscEstimator de(est, m, std::move(clips), s.face_normals(), ds, run.storage);
  VertexSums sums(m.size());
  PassCounters pc;
  de.add_pass(segs, sums, pc, "", {});
  PerVertex pv;
  pv.cand.assign(sums.cand.begin(), sums.cand.end());
  for (const SideSums& f : sums.front) {
    pv.hits.push_back(uint32_t(f.hits));
    pv.sum.push_back(f.sum), pv.sq.push_back(f.sq), pv.mom_u.push_back(f.mom_u), pv.mom_v.push_back(f.mom_v);
  }
  for (const SideSums& b : sums.back) {
    pv.hits_back.push_back(uint32_t(b.hits));
    pv.sum_back.push_back(b.sum), pv.sq_back.push_back(b.sq);
  }
  pv.dir = sums.dir, pv.dir_back = sums.dir_back;
  return pv;
}

// How many ray copies a pass of run_backend stores (the plain estimator, whole discs).
inline size_t stored_rays(const Scene& s, const SampleMesh& m, const Segments& segs, float r) {
  auto cpu = make_cpu_estimator();
  DiscSetup ds;
  ds.buckets.radius = r;
  ds.buckets.scene_radius = s.radius;
  DiscEstimator de(*cpu, m, whole_discs(m, r), s.face_normals(), ds);
  VertexSums sums(m.size());
  PassCounters pc;
  de.add_pass(segs, sums, pc, "", {});
  return de.buckets().ray_count();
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

// A random soup (write_soup(tris, soup_seed)) in scratch folder `name`, loaded, with its tracer and
// `photons` of its photons traced with `seed` (one pass): the set-up of the tests that run the
// estimators on soups. Built in place (the tracer keeps a reference to the scene).
struct TracedSoup {
  TracedSoup(const std::string& name, int tris, unsigned soup_seed, uint64_t photons, uint64_t seed)
      : lr(load_obj(write_soup(scratch_dir(name), tris, soup_seed))),
        tracer(lr.scene),
        segs(trace_photons(tracer, photons, seed)) {}
  TracedSoup(const TracedSoup&) = delete;
  TracedSoup& operator=(const TracedSoup&) = delete;
  const Scene& scene() const { return lr.scene; }
  LoadResult lr;
  Tracer tracer;
  Segments segs;
};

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

// The oracle's crossings of vertex v's disc from its front, or with back = true from its back,
// with that vertex's plane tolerance (eps is the disc term).
inline oracle::VertexResult oracle_at(const SampleMesh& m, size_t v, const Segments& segs, double r, float eps,
                                      double tie, bool back = false) {
  const double s = back ? -1.0 : 1.0;
  return oracle::estimate(segs, {m.pos[v].x, m.pos[v].y, m.pos[v].z}, {s * m.nrm[v].x, s * m.nrm[v].y, s * m.nrm[v].z},
                          r, tp_plane_tolerance(eps, m.pos[v]), tie);
}

}  // namespace tpde::test
