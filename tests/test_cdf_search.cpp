// CdfSearch (host/common/cdf_search.h): the guide table must give std::upper_bound's index for
// every draw, at the cells' edges, at the entries themselves, past the total and with runs of
// equal entries (sources of zero power), so that photons pick the same sources as a binary search.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "common/cdf_search.h"

namespace tpde {
namespace {

size_t plain(const std::vector<double>& cdf, double u) {
  return size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
}

TEST(CdfSearch, SameIndexAsUpperBound) {
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> U(0, 1);
  for (const size_t n : {size_t(1), size_t(2), size_t(3), size_t(17), size_t(1000), size_t(65537)}) {
    SCOPED_TRACE("n " + std::to_string(n));
    // Weights over 12 orders of magnitude, a third of them zero (repeated entries).
    std::vector<double> cdf;
    double total = 0;
    for (size_t i = 0; i < n; ++i) {
      const double w = U(g) < 0.33 && n > 1 ? 0.0 : std::pow(10.0, 12.0 * U(g) - 6.0);
      cdf.push_back(total += w);
    }
    const CdfSearch s(cdf);
    std::vector<double> draws;
    for (int i = 0; i < 20000; ++i) draws.push_back(U(g) * total);
    for (const double e : cdf)  // the entries, and their neighbours
      for (const double d : {e, std::nextafter(e, 0.0), std::nextafter(e, 2 * total)}) draws.push_back(d);
    const size_t cells = std::min<size_t>(n, size_t(1) << 22);
    for (size_t k = 0; k <= cells; k += std::max<size_t>(1, cells / 500)) {  // the cells' edges
      const double edge = double(k) * (total / double(cells));
      for (const double d : {edge, std::nextafter(edge, 0.0), std::nextafter(edge, 2 * total)}) draws.push_back(d);
    }
    for (const double d : {0.0, -1.0, total, 2 * total, std::nextafter(total, 0.0)}) draws.push_back(d);
    for (const double u : draws) ASSERT_EQ(s.upper_bound(u), plain(cdf, u)) << "u " << u;
  }
}

TEST(CdfSearch, EntriesOnTheCellEdges) {
  // Equal weights put the entries on the guide cells' edges, where the cell of a draw just below an
  // entry can round up: the draws just below, at and above each entry.
  for (const double w : {0.1, 1.0 / 3.0, 7.3e-5, 1e9 / 7})
    for (const size_t n : {size_t(3), size_t(77), size_t(1000), size_t(100000)}) {
      std::vector<double> cdf;
      for (size_t i = 0; i < n; ++i) cdf.push_back(double(i + 1) * w);
      const CdfSearch s(cdf);
      for (const double e : cdf)
        for (const double u : {std::nextafter(e, 0.0), e, std::nextafter(e, 1e300)})
          ASSERT_EQ(s.upper_bound(u), plain(cdf, u)) << "w " << w << " n " << n << " u " << u;
    }
}

TEST(CdfSearch, DrawsAtTheTotalAndBeyondTheTable) {
  // A draw equal to the total lands in the last cell, whose upper entry does not exceed it: the
  // answer is past the end (a review's counterexample, for a search that trusted the cell).
  const std::vector<double> one{0x1.e96f2badfb109p+18};
  EXPECT_EQ(CdfSearch(one).upper_bound(one.back()), 1u);
  EXPECT_EQ(CdfSearch(one).upper_bound(std::nextafter(one.back(), 0.0)), 0u);
  // NaN, infinities and a total whose cells overflow take the plain search.
  EXPECT_EQ(CdfSearch(one).upper_bound(std::nan("")), plain(one, std::nan("")));
  EXPECT_EQ(CdfSearch(one).upper_bound(INFINITY), 1u);
  const std::vector<double> tiny{1e-320, 2e-320}, huge{1.0, INFINITY};
  for (const double u : {0.0, 1e-320, 1.5e-320, 3e-320}) EXPECT_EQ(CdfSearch(tiny).upper_bound(u), plain(tiny, u));
  for (const double u : {0.0, 1.0, 2.0, double(INFINITY)}) EXPECT_EQ(CdfSearch(huge).upper_bound(u), plain(huge, u));
  // More sources than the table's 2^22 cells.
  std::vector<double> many;
  for (size_t i = 0; i < (size_t(1) << 22) + 12345; ++i) many.push_back(double(i / 3 + 1));
  const CdfSearch s(many);
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> U(0, 1);
  for (int i = 0; i < 20000; ++i) {
    const double u = U(g) * many.back();
    ASSERT_EQ(s.upper_bound(u), plain(many, u)) << "u " << u;
  }
  for (const double e : {many[0], many[1000000], many.back()})
    for (const double u : {std::nextafter(e, 0.0), e}) ASSERT_EQ(s.upper_bound(u), plain(many, u)) << "u " << u;
}

TEST(CdfSearch, EmptyAndZeroTotal) {
  EXPECT_EQ(CdfSearch().upper_bound(0.5), 0u);
  const std::vector<double> zero{0, 0, 0};
  EXPECT_EQ(CdfSearch(zero).upper_bound(0.0), 3u);
  EXPECT_EQ(CdfSearch(zero).upper_bound(-1.0), 0u);
}

}  // namespace
}  // namespace tpde
