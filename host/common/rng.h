// Counter-based random numbers: each photon's stream is seeded from (seed, photon index) alone,
// so results are bitwise identical whatever the thread count or pass split.
#pragma once
#include <cstdint>

namespace tpde {

constexpr uint64_t splitmix64_mix(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// SplitMix64 stream (Steele, Lea, Flood 2014): passes BigCrush, one add and a mix per draw.
class Rng {
 public:
  Rng(uint64_t seed, uint64_t index)
      : state_(splitmix64_mix(seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull) ^
               splitmix64_mix(index + 0xD1B54A32D192ED03ull)) {}
  uint64_t next_u64() {
    state_ += 0x9E3779B97F4A7C15ull;
    return splitmix64_mix(state_);
  }
  // Uniform in [0, 1) with 24 random bits: every value is exactly representable as a float.
  float next_float() { return float(next_u64() >> 40) * (1.0f / 16777216.0f); }

 private:
  uint64_t state_;
};

}  // namespace tpde
