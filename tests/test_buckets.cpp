// The ray discretization is conservative: the bucketed CPU path counts exactly the crossings the
// brute-force double oracle finds (up to ties within rounding of the disc rim or plane), on random
// scenes, for several patch resolutions, tile sizes and cell shapes, with and without the Plücker
// pre-test; cells are taller than wide only where square ones would hold few rays; the tile size
// changes no bit; and
// buckets shared between estimators (the refinement's rounds) give each the same bits as its own.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <random>

#include "common/vec.h"
#include "estimate_helper.h"
#include "trace/tracer.h"

using namespace tpde;

namespace {

struct Case {
  int patches_per_face, tile_size;
  bool plucker;
  float radius_fraction;
  float cell_aspect = 0.f;  // 0: square cells
  int slabs = 0;            // 0: chosen (8)
};

// "patches3_tile1_plucker_r5pct": readable test names and failure messages.
std::string describe(const Case& c) {
  return "patches" + (c.patches_per_face ? std::to_string(c.patches_per_face) : std::string("Auto")) + "_tile" +
         std::to_string(c.tile_size) + (c.plucker ? "_plucker" : "_exact") + "_r" +
         std::to_string(int(c.radius_fraction * 1000 + 0.5f)) + "permille" +
         (c.cell_aspect > 0.f ? "_tall" + std::to_string(int(c.cell_aspect * 10 + 0.5f)) : std::string()) +
         (c.slabs > 0 ? "_slabs" + std::to_string(c.slabs) : std::string());
}
void PrintTo(const Case& c, std::ostream* os) { *os << describe(c); }

class BucketConservative : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(BucketConservative, MatchesOracleOnRandomSoup) {
  const Case c = GetParam();
  const test::TracedSoup soup("buckets", 40, 3, 20000, 5);
  const Scene& s = soup.scene();
  const Segments& segs = soup.segs;
  SampleMesh pts = test::random_points(300, 8, 1.f);
  SampleMesh mesh = build_sample_mesh(s);
  const float r = c.radius_fraction * s.radius, eps = plane_tolerance(r);
  auto cpu = make_cpu_estimator();
  test::BackendRun run{c.patches_per_face, c.tile_size, c.plucker};
  run.cell_aspect = c.cell_aspect;
  run.slabs = c.slabs;
  for (const SampleMesh* m : {&pts, &mesh}) {
    test::PerVertex got = test::run_backend(*cpu, s, *m, segs, r, run);
    long total = 0, ambiguous = 0;
    for (size_t v = 0; v < m->size(); ++v) {
      // Ties: within a few float ulps of the scene size of flipping (rounding decides those).
      oracle::VertexResult ref = test::oracle_at(*m, v, segs, r, eps, 1e-6 * s.radius);
      total += ref.hits;
      ambiguous += ref.ambiguous;
      ASSERT_LE(std::abs(int(got.hits[v]) - ref.hits), ref.ambiguous)
          << "vertex " << v << " oracle " << ref.hits << " bucketed " << got.hits[v];
      ASSERT_LE(got.hits[v], got.cand[v]);
    }
    EXPECT_GT(total, 100);
    EXPECT_LT(ambiguous, total / 20 + 10) << "ties must stay rare, or the comparison above proves little";
  }
}

INSTANTIATE_TEST_SUITE_P(Resolutions, BucketConservative,
                         ::testing::Values(Case{1, 64, true, 0.05f}, Case{3, 1, true, 0.05f}, Case{0, 64, true, 0.02f},
                                           Case{0, 17, false, 0.02f}, Case{16, 256, true, 0.01f},
                                           Case{40, 64, true, 0.1f}, Case{0, 64, true, 0.02f, 4.f},
                                           Case{3, 17, false, 0.05f, 2.5f},
                                           // --slabs: one slab (the paper's patches), a few, and the
                                           // most (segments span many thin slabs), against the oracle.
                                           Case{3, 64, true, 0.05f, 0.f, 1}, Case{0, 64, false, 0.02f, 0.f, 3},
                                           Case{3, 64, true, 0.05f, 0.f, 64}),
                         [](const auto& info) { return describe(info.param); });

// Discs centred on the scene's bounding sphere reach out of it, and a grazing segment can cross
// one well past where it leaves the sphere: its depth range must run to the discs' sphere (the
// scene's grown by the largest radius), or the copy in the disc's slab is never stored: Sponza's
// corner vertices would each lose one crossing so, and the count would change with the patch count.
TEST(BucketConservative, DiscsOnTheSceneSphereKeepTheCrossingsPastIt) {
  const test::TracedSoup soup("buckets-rim", 40, 3, 20000, 5);
  const Scene& s = soup.scene();
  std::mt19937 g(11);
  std::normal_distribution<float> N;
  SampleMesh rim;
  auto unit = [&] {
    float3 d{N(g), N(g), N(g)};
    return d * (1.f / std::sqrt(dot(d, d)));
  };
  for (int i = 0; i < 400; ++i) {
    rim.pos.push_back(unit() * (0.999f * s.radius));
    rim.nrm.push_back(unit());
    rim.mesh.push_back(0);
    rim.material.push_back(0);
  }
  const float r = 0.1f * s.radius, eps = plane_tolerance(r);
  // The case this test is for must occur: crossings of rim discs outside the scene's sphere (the
  // oracle's crossing points).
  const double beyond = 1.0005 * double(s.radius);
  int outside = 0;
  for (size_t v = 0; v < rim.size(); ++v)
    for (const Segment& seg : soup.segs) {
      const oracle::Crossing x = oracle::crossing(seg, {rim.pos[v].x, rim.pos[v].y, rim.pos[v].z},
                                                  {rim.nrm[v].x, rim.nrm[v].y, rim.nrm[v].z}, r, eps);
      outside += x.hit && oracle::dot(x.point, x.point) > beyond * beyond;
    }
  ASSERT_GT(outside, 10) << "no rim crossings outside the scene's sphere: the test would prove nothing";
  auto cpu = make_cpu_estimator();
  for (int patches : {3, 8}) {
    test::PerVertex got = test::run_backend(*cpu, s, rim, soup.segs, r, test::BackendRun{patches, 64, false});
    long total = 0;
    for (size_t v = 0; v < rim.size(); ++v) {
      oracle::VertexResult ref = test::oracle_at(rim, v, soup.segs, r, eps, 1e-6 * s.radius);
      total += ref.hits;
      ASSERT_LE(std::abs(int(got.hits[v]) - ref.hits), ref.ambiguous)
          << patches << " patches: vertex " << v << " oracle " << ref.hits << " bucketed " << got.hits[v];
    }
    EXPECT_GT(total, 100);
  }
}

TEST(Frames, CellsAreTallerOnlyWhereSquareOnesHoldFewRays) {
  EXPECT_EQ(choose_cell_aspect(0.0), 1.f);  // unknown: square
  EXPECT_EQ(choose_cell_aspect(100.0), 1.f);
  EXPECT_EQ(choose_cell_aspect(4.0), 1.f);
  EXPECT_FLOAT_EQ(choose_cell_aspect(2.0), 2.f);
  EXPECT_EQ(choose_cell_aspect(0.1), 4.f);  // at most 4 times
  // In the frames: rays expected at 0.25 per square cell make cells 4 times taller, with a
  // quarter of the rows; none expected keeps them square.
  const std::vector<float4> pos{{0, 0, 0, 0}, {0.6f, 0.4f, 0.1f, 0}}, nrm{{0, 0, 1, 0}, {0, 0, 1, 0}};
  const std::vector<dev::uint4> side(2, dev::uint4{TP_NO_CLIP, TP_NO_CLIP, 0, 0});
  const std::vector<float> rad(2, 0.05f);
  BucketParams bp;
  bp.radius = 0.05f;
  bp.patches_per_face = 2, bp.slabs = 1;
  const BucketFrames square = make_frames(pos, nrm, side, rad, bp);
  EXPECT_EQ(square.cell_aspect, 1.f);
  bp.expected_rays = size_t(0.25 * double(square.cells) / 1.5);
  const BucketFrames tall = make_frames(pos, nrm, side, rad, bp);
  EXPECT_NEAR(tall.cell_aspect, 4.f, 0.05f);
  for (size_t k = 0; k < square.patches.size(); ++k) {
    const dev::TpPatch &a = square.patches[k], &b = tall.patches[k];
    EXPECT_EQ(a.grid.x, b.grid.x) << k;
    if (a.grid.w) continue;  // an empty sub-patch
    EXPECT_EQ(a.G.x, a.G.z) << k;
    EXPECT_FLOAT_EQ(b.G.x, b.G.z * tall.cell_aspect) << k;
    EXPECT_LE(b.grid.y - 2, (a.grid.y - 2 + 3) / 4 + 1) << k;  // ceil(extent / 4h), within rounding
  }
  EXPECT_LT(tall.cells, square.cells);
}

// A vertex reads its own footprint's rows of each entry, in the entries' patch order, whatever tile
// it is in: the tile size changes no bit of any sum, crossing or candidate count (so the CPU path
// can take larger tiles than an OpenCL work-group, Estimator::preferred_tile_size).
TEST(Tiles, TheirSizeChangesNoBit) {
  const test::TracedSoup traced("tile-sizes", 40, 7, 40000, 9);
  const Scene& s = traced.scene();
  const Segments& segs = traced.segs;
  auto cpu = make_cpu_estimator();
  // 256 where every thread has 8 tiles of them, else fewer, down to 64.
  const size_t threads =
      std::max<size_t>(1, tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  EXPECT_EQ(cpu->preferred_tile_size(256 * 8 * threads), 256u);
  EXPECT_EQ(cpu->preferred_tile_size(100 * 8 * threads), 64u);
  EXPECT_EQ(cpu->preferred_tile_size(0), 64u);
  // The soup's own mesh, and 2,000 points in several tiles of every size (one-sided: the tiles'
  // normal cones skip patches; two-sided: none are skipped).
  const SampleMesh soup = build_sample_mesh(s), points = test::random_points(2000, 12, 1.f);
  for (const SampleMesh* m : {&soup, &points})
    for (bool two_sided : {false, true}) {
      SCOPED_TRACE(std::to_string(m->size()) + (two_sided ? " vertices, two-sided" : " vertices, one-sided"));
      test::BackendRun run;
      run.flags = TP_CONCAVE_FIX | TP_BOUNDARY_FIX;
      run.two_sided = two_sided;
      run.tile_size = 64;
      const test::PerVertex a = test::run_backend(*cpu, s, *m, segs, 0.05f * s.radius, run);
      for (int tile : {1, 256, 1000}) {
        run.tile_size = tile;
        const test::PerVertex b = test::run_backend(*cpu, s, *m, segs, 0.05f * s.radius, run);
        for (size_t v = 0; v < m->size(); ++v) {
          ASSERT_EQ(a.hits[v], b.hits[v]) << tile << " " << v;
          ASSERT_EQ(a.hits_back[v], b.hits_back[v]) << tile << " " << v;
          ASSERT_EQ(a.cand[v], b.cand[v]) << tile << " " << v;
          for (int k = 0; k < 3; ++k) {
            ASSERT_EQ(a.sum[v][k], b.sum[v][k]) << tile << " " << v;
            ASSERT_EQ(a.sum_back[v][k], b.sum_back[v][k]) << tile << " " << v;
            ASSERT_EQ(a.sq[v][k], b.sq[v][k]) << tile << " " << v;
          }
        }
      }
      long hits = 0;
      for (size_t v = 0; v < m->size(); ++v) hits += a.hits[v] + a.hits_back[v];
      EXPECT_GT(hits, 1000);
    }
}

// The refinement's rounds share one BucketStorage: an estimator whose buckets were last built by
// another (more vertices, other frames and cells, more copies) must count and sum exactly as with
// fresh buckets of its own, and a smaller build must not leave the larger one's copies behind.
TEST(BucketStorage, SharedBucketsGiveEachEstimatorItsOwnBits) {
  const test::TracedSoup soup("bucket-storage", 40, 3, 20000, 5);
  const Scene& s = soup.scene();
  const Segments& segs = soup.segs;
  const SampleMesh big = build_sample_mesh(s), few = test::random_points(40, 8, 1.f);
  auto cpu = make_cpu_estimator();
  const float r = 0.05f * s.radius;
  BucketStorage shared;
  test::BackendRun run;
  run.storage = &shared;
  const test::PerVertex big_shared = test::run_backend(*cpu, s, big, segs, 2 * r, run);
  const size_t big_capacity = shared.capacity_bytes();
  const test::PerVertex few_shared = test::run_backend(*cpu, s, few, segs, r, run);
  EXPECT_GE(shared.capacity_bytes(), big_capacity) << "arrays keep their memory (they grow where a build needs more)";
  const test::PerVertex few_own = test::run_backend(*cpu, s, few, segs, r);
  const test::PerVertex big_own = test::run_backend(*cpu, s, big, segs, 2 * r);
  for (const auto& [a, b] : {std::pair{&few_shared, &few_own}, std::pair{&big_shared, &big_own}}) {
    EXPECT_EQ(a->hits, b->hits);
    EXPECT_EQ(a->cand, b->cand);
    ASSERT_EQ(a->sum.size(), b->sum.size());
    for (size_t v = 0; v < a->sum.size(); ++v) EXPECT_EQ(a->sum[v], b->sum[v]) << "vertex " << v;
  }
  long hits = 0;
  for (auto h : few_own.hits) hits += long(h);
  EXPECT_GT(hits, 100) << "the comparison needs crossings";
}
