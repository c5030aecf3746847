// The ray discretization is conservative: the bucketed CPU path counts exactly the crossings the
// brute-force double oracle finds (up to ties within rounding of the disc rim or plane), on random
// scenes, for several patch resolutions and tile sizes, with and without the Plücker pre-test; and
// buckets shared between estimators (the refinement's rounds) give each the same bits as its own.
#include <gtest/gtest.h>

#include "estimate_helper.h"
#include "trace/tracer.h"

using namespace tpde;

namespace {

struct Case {
  int patches_per_face, tile_size;
  bool plucker;
  float radius_fraction;
};

// "patches3_tile1_plucker_r5pct": readable test names and failure messages.
std::string describe(const Case& c) {
  return "patches" + (c.patches_per_face ? std::to_string(c.patches_per_face) : std::string("Auto")) + "_tile" +
         std::to_string(c.tile_size) + (c.plucker ? "_plucker" : "_exact") + "_r" +
         std::to_string(int(c.radius_fraction * 1000 + 0.5f)) + "permille";
}
void PrintTo(const Case& c, std::ostream* os) { *os << describe(c); }

class BucketConservative : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(BucketConservative, MatchesOracleOnRandomSoup) {
  const Case c = GetParam();
  auto dir = test::scratch_dir("buckets");
  LoadResult lr = load_obj(test::write_soup(dir, 40, 3));
  const Scene& s = lr.scene;
  Tracer tracer(s);
  const Segments segs = test::trace_photons(tracer, 20000, 5);
  SampleMesh pts = test::random_points(300, 8, 1.f);
  SampleMesh mesh = build_sample_mesh(s);
  const float r = c.radius_fraction * s.radius, eps = plane_tolerance(r);
  auto cpu = make_cpu_estimator();
  for (const SampleMesh* m : {&pts, &mesh}) {
    test::PerVertex got = test::run_backend(*cpu, s, *m, segs, r, {c.patches_per_face, c.tile_size, c.plucker});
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
                         ::testing::Values(Case{1, 64, true, 0.05f}, Case{3, 1, true, 0.05f},
                                           Case{0, 64, true, 0.02f}, Case{0, 17, false, 0.02f},
                                           Case{16, 256, true, 0.01f}, Case{40, 64, true, 0.1f}),
                         [](const auto& info) { return describe(info.param); });

// The refinement's rounds share one BucketStorage: an estimator whose buckets were last built by
// another (more vertices, other frames and cells, more copies) must count and sum exactly as with
// fresh buckets of its own, and a smaller build must not leave the larger one's copies behind.
TEST(BucketStorage, SharedBucketsGiveEachEstimatorItsOwnBits) {
  auto dir = test::scratch_dir("bucket-storage");
  LoadResult lr = load_obj(test::write_soup(dir, 40, 3));
  const Scene& s = lr.scene;
  Tracer tracer(s);
  const Segments segs = test::trace_photons(tracer, 20000, 5);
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
