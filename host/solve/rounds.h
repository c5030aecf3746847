// When a solve in rounds stops (--target-error, --time-limit; Options says what a round is): after
// a round, when the error reached is at most the target; or when another round, taking as long as
// the last, would end after the time limit; or when another round's photon indices would pass
// 2^64 - 1. At least one round always runs. Without a time limit the decision depends on the sums
// alone, so the same seed stops after the same round.
#pragma once
#include <cstdint>
#include <limits>
#include <string>

#include <tpde/options.h>

namespace tpde {

inline bool in_rounds(const Options& o) { return o.target_error > 0 || o.time_limit > 0; }

class RoundStop {
 public:
  explicit RoundStop(const Options& o) : o_(o) {}
  // After round `round` (from 0): its error reached, its own seconds and the solve's so far.
  bool done(uint64_t round, double error, double round_seconds, double elapsed) {
    rounds_ = round + 1;
    if (o_.target_error > 0 && error <= o_.target_error) return reason_ = "target", true;
    if (o_.time_limit > 0 && elapsed + round_seconds > o_.time_limit) return reason_ = "time", true;
    if (rounds_ >= std::numeric_limits<uint64_t>::max() / o_.photons) return reason_ = "photons", true;
    return false;
  }
  // A rank other than 0 of a shared solve (solve/rank_split.h) does as rank 0 decided.
  void follow(uint64_t round, bool done) {
    rounds_ = round + 1;
    if (done) reason_ = "ranks";
  }
  uint64_t rounds() const { return rounds_; }
  const std::string& reason() const { return reason_; }

 private:
  const Options& o_;
  uint64_t rounds_ = 1;
  std::string reason_;
};

}  // namespace tpde
