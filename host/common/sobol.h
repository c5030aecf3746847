// The Sobol sequence in 8 dimensions, 32-bit, with hash-based Owen scrambling: point i of
// dimension d is a function of (i, d, scramble seed) alone, so photon i draws the same numbers
// whatever the thread count, the passes or the rounds. Direction numbers come from the primitive
// polynomials of degrees 1 to 5 (dimension 0 is van der Corput's radical inverse) with the usual
// recurrence V_k = V_{k-s} ^ (V_{k-s} >> s) ^ sum_j a_j V_{k-j}; any odd initial m_k < 2^k gives a
// Sobol sequence, these are the common choices. The scramble is Laine and Karras's permutation
// (with Burley's 2020 constants) on the bit-reversed value: each output bit depends only on the
// bits above it, so every 2^m-point block stays stratified in each dimension (a (0, m, 1)-net).
#pragma once
#include <array>
#include <cstdint>

namespace tpde {

constexpr int kSobolDims = 8;

namespace sobol_detail {

struct Poly {
  int s;          // degree
  uint32_t a;     // inner coefficients a_1 .. a_{s-1}, a_1 the highest bit
  uint32_t m[5];  // initial direction integers m_1 .. m_s
};
constexpr Poly kPolys[kSobolDims - 1] = {
    {1, 0, {1}},          {2, 1, {1, 3}},        {3, 1, {1, 3, 1}},        {3, 2, {1, 1, 1}},
    {4, 1, {1, 1, 3, 3}}, {4, 4, {1, 3, 5, 13}}, {5, 2, {1, 1, 5, 5, 17}},
};

using Table = std::array<std::array<uint32_t, 32>, kSobolDims>;

constexpr Table make_table() {
  Table v{};
  for (int k = 0; k < 32; ++k) v[0][size_t(k)] = uint32_t(1) << (31 - k);
  for (int d = 1; d < kSobolDims; ++d) {
    const Poly& p = kPolys[d - 1];
    auto& w = v[size_t(d)];
    for (int k = 0; k < p.s; ++k) w[size_t(k)] = p.m[k] << (31 - k);
    for (int k = p.s; k < 32; ++k) {
      uint32_t x = w[size_t(k - p.s)] ^ (w[size_t(k - p.s)] >> p.s);
      for (int j = 1; j < p.s; ++j)
        if ((p.a >> (p.s - 1 - j)) & 1u) x ^= w[size_t(k - j)];
      w[size_t(k)] = x;
    }
  }
  return v;
}

inline constexpr Table kTable = make_table();

constexpr uint32_t reverse_bits(uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0F0F0F0Fu) | ((x & 0x0F0F0F0Fu) << 4);
  x = ((x >> 8) & 0x00FF00FFu) | ((x & 0x00FF00FFu) << 8);
  return (x >> 16) | (x << 16);
}

}  // namespace sobol_detail

// Unscrambled point `index` of dimension `dim` (0 .. kSobolDims - 1), as a 32-bit fraction.
constexpr uint32_t sobol32(uint32_t index, int dim) {
  uint32_t x = 0;
  for (int k = 0; index; ++k, index >>= 1)
    if (index & 1u) x ^= sobol_detail::kTable[size_t(dim)][size_t(k)];
  return x;
}

// All kSobolDims dimensions of point `index` at once: sobol32(index, d) for every d. One pass over
// the index's bits with a mask instead of a branch, the dimensions side by side (the compiler
// makes this one vector xor per bit), because photon tracing draws every photon's point and the
// branchy per-dimension loop above is too slow for that.
inline std::array<uint32_t, kSobolDims> sobol32_point(uint32_t index) {
  std::array<uint32_t, kSobolDims> x{};
  for (int k = 0; index; ++k, index >>= 1) {
    const uint32_t mask = 0u - (index & 1u);
    for (int d = 0; d < kSobolDims; ++d) x[size_t(d)] ^= sobol_detail::kTable[size_t(d)][size_t(k)] & mask;
  }
  return x;
}

// Nested uniform (Owen) scrambling of a 32-bit fraction by `seed`.
constexpr uint32_t owen_scramble(uint32_t x, uint32_t seed) {
  x = sobol_detail::reverse_bits(x);
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return sobol_detail::reverse_bits(x);
}

}  // namespace tpde
