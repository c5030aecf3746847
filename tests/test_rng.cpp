// The RNG is a pure function of (seed, photon index), and tracing is bitwise deterministic for
// any thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <tbb/global_control.h>

#include <cstring>

#include "common/rng.h"
#include "testkit/scene_gen.h"
#include "test_util.h"
#include "trace/tracer.h"

using namespace tpde;

TEST(Rng, SameSeedAndIndexSameStream) {
  Rng a(42, 1000), b(42, 1000), c(42, 1001), d(43, 1000);
  bool differs_c = false, differs_d = false;
  for (int i = 0; i < 100; ++i) {
    uint64_t x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    differs_c |= x != c.next_u64();
    differs_d |= x != d.next_u64();
  }
  EXPECT_TRUE(differs_c);
  EXPECT_TRUE(differs_d);
}

TEST(Rng, FloatsAreUniformInUnitInterval) {
  Rng r(1, 0);
  double sum = 0, sum2 = 0;
  const int n = 1000000;
  for (int i = 0; i < n; ++i) {
    float x = r.next_float();
    ASSERT_GE(x, 0.f);
    ASSERT_LT(x, 1.f);
    sum += x, sum2 += x * x;
  }
  // Mean 1/2, variance 1/12; 6 sigma bounds for the sample mean.
  EXPECT_NEAR(sum / n, 0.5, 6 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(sum2 / n - (sum / n) * (sum / n), 1.0 / 12, 1e-3);
}

TEST(Tracer, BitwiseIdenticalForOneAndTwoThreads) {
  auto dir = test::scratch_dir("rng-trace");
  write_cornell_box((dir / "cb.obj").string(), 60.0);
  LoadResult lr = load_obj((dir / "cb.obj").string());
  Tracer tracer(lr.scene);
  TraceConfig cfg;
  cfg.seed = 9;
  cfg.count = cfg.total_photons = 20000;
  Segments one, two;
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
    tracer.trace(cfg, one);
  }
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 2);
    tracer.trace(cfg, two);
  }
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(0, std::memcmp(one.data(), two.data(), one.size() * sizeof(Segment)));
  // Splitting the photons into two passes gives the same segments, in the same order.
  Segments split;
  TraceConfig a = cfg, b = cfg;
  a.count = 7000;
  b.first_photon = 7000;
  b.count = 13000;
  tracer.trace(a, split);
  tracer.trace(b, split);
  ASSERT_EQ(split.size(), one.size());
  EXPECT_EQ(0, std::memcmp(split.data(), one.data(), one.size() * sizeof(Segment)));
}
