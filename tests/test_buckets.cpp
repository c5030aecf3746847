// The ray discretization is conservative: the bucketed CPU path counts exactly the crossings the
// brute-force double oracle finds (up to ties within rounding of the disc rim or plane), on random
// scenes, for several patch resolutions and tile sizes, with and without the Plücker pre-test.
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
