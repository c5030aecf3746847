// Arithmetic on photon and segment counts that cannot overflow, for counts up to 2^64 - 1:
// blocks of a count (a + b - 1 overflows), and the photons of one pass: pass p of K over N photons
// traces [floor(N p / K), floor(N (p + 1) / K)), so the passes partition [0, N) whatever N and K,
// with the products formed in 128-bit arithmetic (N p overflows 64 bits for N near 2^64).
#pragma once
#include <cstdint>

namespace tpde {

inline uint64_t ceil_div(uint64_t a, uint64_t b) { return a / b + (a % b != 0); }

struct PhotonRange {
  uint64_t first = 0, count = 0;
};

// The power unit of a run of n photons: the least power of two >= n (2^63 at most). Photons carry
// power in units of 1 / power_unit(n), so two runs' photon powers differ by a power of two, which
// scales every float sum exactly.
inline uint64_t power_unit(uint64_t n) {
  uint64_t u = 1;
  while (u < n && u < (uint64_t(1) << 63)) u <<= 1;
  return u;
}

inline PhotonRange pass_photons(uint64_t photons, uint64_t pass, uint64_t passes) {
  using u128 = unsigned __int128;
  const uint64_t a = uint64_t(u128(photons) * pass / passes);
  const uint64_t b = uint64_t(u128(photons) * (pass + 1) / passes);
  return {a, b - a};
}

}  // namespace tpde
