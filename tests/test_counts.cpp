// Counts near 2^64 (issue 12): block counts and pass ranges can overflow there (a photon count of
// 2^64 - 1 would trace nothing), so they are tested at the top of the range.
#include <gtest/gtest.h>

#include "common/counts.h"

using namespace tpde;

namespace {
constexpr uint64_t kMax = ~uint64_t(0);  // 2^64 - 1
}

TEST(Counts, CeilDivDoesNotOverflowAtTheTop) {
  EXPECT_EQ(ceil_div(kMax, 16384), uint64_t(1) << 50);
  EXPECT_EQ(ceil_div(kMax, 1), kMax);
  EXPECT_EQ(ceil_div(kMax, kMax), 1u);
  EXPECT_EQ(ceil_div(0, 7), 0u);
  EXPECT_EQ(ceil_div(kMax - 1, kMax), 1u);
}

// The passes partition [0, N): each starts where the previous one ended, the last ends at N, and
// every pass holds floor(N / K) or ceil(N / K) photons.
TEST(Counts, PassRangesPartitionTheTopOfTheRange) {
  for (uint64_t N : {kMax, kMax - 1, uint64_t(1) << 63, uint64_t(1000003)})
    for (uint64_t K :
         {uint64_t(1), uint64_t(2), uint64_t(3), uint64_t(7), (uint64_t(1) << 32) + 1, uint64_t(1) << 63, kMax}) {
      if (K > N) continue;
      for (uint64_t p : {uint64_t(0), uint64_t(1), K / 2, K - 2, K - 1}) {
        if (p >= K) continue;
        const PhotonRange r = pass_photons(N, p, K);
        EXPECT_GE(r.count, N / K) << N << " " << K << " " << p;
        EXPECT_LE(r.count, ceil_div(N, K)) << N << " " << K << " " << p;
        if (p + 1 < K) {
          EXPECT_EQ(pass_photons(N, p + 1, K).first, r.first + r.count) << N << " " << K << " " << p;
        }
        if (p == 0) {
          EXPECT_EQ(r.first, 0u);
        }
        if (p == K - 1) {
          EXPECT_EQ(r.first + r.count, N) << N << " " << K;
        }
      }
    }
}
