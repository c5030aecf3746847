// The statistical check shared by the accuracy tests. Where every segment carries the same power
// phi, a vertex's estimate is E = phi K / A (K crossings, A the disc area it is divided by), and K
// is a sum of N nearly independent photon contributions: Poisson-like with mean
// lambda = E_ref A / phi. Each vertex must satisfy |K - lambda| <= 5 sqrt(lambda) + 3 (5 sigma,
// plus a little for the discreteness of small counts), and the mean of the standardised errors
// over n vertices must lie within 5 / sqrt(n) of zero, which exposes a bias of a fraction of sigma.
#pragma once
#include <gtest/gtest.h>

#include <cmath>

namespace tpde::test {

struct PoissonCheck {
  double sum_z = 0;
  int n = 0;
  void add(double k, double lambda) {
    EXPECT_LE(std::fabs(k - lambda), 5 * std::sqrt(lambda) + 3) << "count " << k << " expected " << lambda;
    sum_z += (k - lambda) / std::sqrt(std::max(lambda, 1.0));
    ++n;
  }
  void finish(int min_n = 20) {
    ASSERT_GE(n, min_n);
    EXPECT_LT(std::fabs(sum_z / n), 5.0 / std::sqrt(double(n))) << "mean standardised error " << sum_z / n;
  }
};

}  // namespace tpde::test
