// One side (front or back) of one vertex's sums over photons: what a pass adds to the solve's totals.
#pragma once
#include <array>
#include <cstdint>
#include <type_traits>

namespace tpde {

struct SideSums {
  std::array<double, 3> sum{};             // power of the counted segments (or impacts), per channel
  std::array<double, 3> mom_u{}, mom_v{};  // tpde's clipped sides: sum times the crossing's (u, v) / r (moment_fit.h)
  std::array<double, 3> sq{};              // the sum of the squares of those powers (standard errors)
  // Over the passes, the sum of the square of each pass's own sum: the spread between passes
  // scrambled independently (solve/replicate_error.h).
  std::array<double, 3> pass_sq{};
  uint64_t hits = 0;  // crossings (impacts) counted

  // One pass's sums: its pass_sq is the square of its own sum, per channel.
  static SideSums pass(const std::array<double, 3>& sum, const std::array<double, 3>& mom_u,
                       const std::array<double, 3>& mom_v, const std::array<double, 3>& sq, uint64_t hits) {
    SideSums s{sum, mom_u, mom_v, sq, {}, hits};
    for (int c = 0; c < 3; ++c) s.pass_sq[c] = sum[c] * sum[c];
    return s;
  }

  SideSums& operator+=(const SideSums& o) {
    for (int c = 0; c < 3; ++c) {
      sum[c] += o.sum[c], mom_u[c] += o.mom_u[c], mom_v[c] += o.mom_v[c];
      sq[c] += o.sq[c], pass_sq[c] += o.pass_sq[c];
    }
    hits += o.hits;
    return *this;
  }
};

// One side of one vertex's direction sums (--sh): per world axis, per channel, the sum of the
// counted weights times the axis's component of the direction the light arrived from.
struct DirSums {
  std::array<std::array<double, 3>, 3> m{};  // m[axis][channel]
  DirSums& operator+=(const DirSums& o) {
    for (int a = 0; a < 3; ++a)
      for (int c = 0; c < 3; ++c) m[a][c] += o.m[a][c];
    return *this;
  }
};

// Ranks send these as raw bytes (solve/rank_split.cpp): no padding, nothing but the numbers.
static_assert(std::is_trivially_copyable_v<SideSums> && sizeof(SideSums) == 16 * sizeof(double));
static_assert(std::is_trivially_copyable_v<DirSums> && sizeof(DirSums) == 9 * sizeof(double));

}  // namespace tpde
