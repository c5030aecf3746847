// The numbers one photon draws: with the Sobol sampler its first kSobolDims draws (source choice,
// start point, direction, then the first bounce's roulette and direction) are the dimensions of
// point (index mod 2^32) of the scrambled Sobol sequence (common/sobol.h), scrambled per dimension
// by the seed, index / 2^32 and the photon's replicate (its pass: passes scrambled independently
// give the error bars their spread, solve/replicate_error.h); every later draw, and every draw of
// the random sampler, comes from the photon's own counter-based stream (common/rng.h). Either way
// the numbers depend on (seed, index, replicate) alone.
#pragma once
#include <cstdint>

#include "common/rng.h"
#include "common/sobol.h"

namespace tpde {

class PhotonSampler {
 public:
  PhotonSampler(uint64_t seed, uint64_t index, bool sobol, uint64_t replicate = 0) : rng_(seed, index), sobol_(sobol) {
    if (sobol) {
      scramble_ = splitmix64_mix(seed * 0xD6E8FEB86659FD93ull ^ splitmix64_mix((index >> 32) + 0x5851F42D4C957F2Dull));
      if (replicate) scramble_ = splitmix64_mix(scramble_ ^ splitmix64_mix(replicate * 0xA0761D6478BD642Full));
      point_ = sobol32_point(uint32_t(index));
    }
  }
  // Uniform in [0, 1) with 24 bits: exactly representable as a float.
  float next_float() {
    if (sobol_ && dim_ < kSobolDims) return float(next_sobol() >> 8) * (1.0f / 16777216.0f);
    return rng_.next_float();
  }
  // 64 uniform bits: the Sobol dimension's 32 above 32 of the stream (which spread the draw over its
  // stratum of 2^-32).
  uint64_t next_u64() {
    if (sobol_ && dim_ < kSobolDims) {
      const uint64_t hi = next_sobol();
      return hi << 32 | (rng_.next_u64() >> 32);
    }
    return rng_.next_u64();
  }

 private:
  uint32_t next_sobol() {
    const int d = dim_++;
    const uint32_t seed = uint32_t(splitmix64_mix(scramble_ + uint64_t(d) * 0x9E3779B97F4A7C15ull) >> 32);
    return owen_scramble(point_[size_t(d)], seed);
  }

  Rng rng_;
  uint64_t scramble_ = 0;
  std::array<uint32_t, kSobolDims> point_{};  // the unscrambled Sobol point (index mod 2^32)
  int dim_ = 0;
  bool sobol_;
};

}  // namespace tpde
