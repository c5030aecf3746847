// The RNG is a pure function of (seed, photon index), and tracing is bitwise deterministic for
// any thread count.
#include <gtest/gtest.h>

#include <tbb/global_control.h>
#include <cmath>

#include <cstring>

#include "common/rng.h"
#include "common/sobol.h"
#include "test_util.h"
#include "testkit/scene_gen.h"
#include "trace/photon_sampler.h"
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
  for (bool sobol : {false, true}) {
    SCOPED_TRACE(sobol ? "sobol" : "random");
    TraceConfig cfg;
    cfg.seed = 9;
    cfg.sobol = sobol;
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
}

// Owen-scrambled Sobol points stay stratified: in every dimension, each block of 2^m consecutive
// points from index 0 puts exactly one point in each interval [k / 2^m, (k + 1) / 2^m); and
// dimensions 0 and 1 of the first 2^10 points fill every 2^5 x 2^5 cell once (a (0, 10, 2)-net).
TEST(Sobol, ScrambledPointsAreStratified) {
  for (uint32_t seed : {0u, 12345u, 0xDEADBEEFu})
    for (int d = 0; d < kSobolDims; ++d) {
      std::vector<int> bins(1024, 0);
      for (uint32_t i = 0; i < 1024; ++i) ++bins[owen_scramble(sobol32(i, d), seed) >> 22];
      for (int b : bins) ASSERT_EQ(b, 1) << "dimension " << d << ", seed " << seed;
    }
  std::vector<int> cells(1024, 0);
  for (uint32_t i = 0; i < 1024; ++i)
    ++cells[(owen_scramble(sobol32(i, 0), 7u) >> 27) * 32 + (owen_scramble(sobol32(i, 1), 99u) >> 27)];
  for (int c : cells) ASSERT_EQ(c, 1);
  // Different scrambles give different points.
  EXPECT_NE(owen_scramble(sobol32(5, 3), 1u), owen_scramble(sobol32(5, 3), 2u));
}

// The all-dimensions form the sampler uses is the per-dimension definition, bit for bit, over
// small indices, every single bit and a spread of large ones.
TEST(Sobol, PointFormMatchesEachDimension) {
  std::vector<uint32_t> idx;
  for (uint32_t i = 0; i < 4096; ++i) idx.push_back(i);
  for (int b = 0; b < 32; ++b) idx.push_back(1u << b);
  for (uint32_t i = 0; i < 4096; ++i) idx.push_back(i * 0x9E3779B9u);
  idx.push_back(0xFFFFFFFFu);
  for (uint32_t i : idx) {
    const auto p = sobol32_point(i);
    for (int d = 0; d < kSobolDims; ++d) ASSERT_EQ(p[size_t(d)], sobol32(i, d)) << "index " << i << ", dim " << d;
  }
}

// The random sampler is the photon's own stream; the Sobol sampler's first draws are the scrambled
// Sobol dimensions, its later ones that stream again; both depend on (seed, index) alone.
TEST(Sobol, PhotonSamplerDrawsByIndex) {
  PhotonSampler random(3, 77, false);
  Rng rng(3, 77);
  for (int k = 0; k < 20; ++k) ASSERT_EQ(random.next_float(), rng.next_float());
  PhotonSampler a(3, 77, true), b(3, 77, true), c(4, 77, true);
  bool differs = false;
  for (int k = 0; k < 2 * kSobolDims; ++k) {
    const float x = a.next_float();
    ASSERT_EQ(x, b.next_float());
    ASSERT_GE(x, 0.f);
    ASSERT_LT(x, 1.f);
    differs |= x != c.next_float();
  }
  EXPECT_TRUE(differs) << "the seed scrambles the points";
}
