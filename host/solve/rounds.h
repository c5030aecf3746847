// A solve's rounds and their passes. The passes (rounds.cpp): one pass's photons traced into
// segments, a round's passes traced then estimated (shared by ranks), their counters into the
// statistics.
//
// When a solve in rounds stops (--target-error, --time-limit; Options says what a round is): after
// a round, when the error reached is at most the target; or when another round, taking as long as
// the last, would end after the time limit; or when another round's photon indices would pass
// 2^64 - 1; or when the caller's monitor asks (Monitor::stop_rounds, a CLI's first Ctrl-C). At
// least one round always runs. Without a time limit or a request the decision depends on the sums
// alone, so the same seed stops after the same round.
#pragma once
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <tpde/options.h>
#include <tpde/scene.h>
#include <tpde/solution.h>

#include "estimate/pass_estimator.h"
#include "solve/rank_split.h"
#include "trace/tracer.h"

namespace tpde {

inline bool in_rounds(const Options& o) { return o.target_error > 0 || o.time_limit > 0; }

// Whether the discs carry nothing: with the direct light from shadow rays they count only light
// that reflected, and none does where no material reflects (no segment is stored).
inline bool discs_carry_nothing(const Scene& scene, const Options& o) {
  return o.direct == Direct::Rays && !scene.reflects();
}

// Whether each pass is scrambled on its own, its spread giving the error bars (Sobol photons with
// replicates > 1; solve/replicate_error.h): then a round has at least o.replicates passes.
inline bool scrambled_passes(const Options& o) { return o.sampler == Sampler::Sobol && o.replicates > 1; }

class RoundStop {
 public:
  explicit RoundStop(const Options& o) : o_(o) {}
  ~RoundStop() { publish(0); }  // rounds that ended by an exception are over too
  // After round `round` (from 0): whether its error met the target, whether the target lies at or
  // below what more photons can reach (the shadow rays' error), its own seconds and the solve's so far.
  bool done(uint64_t round, bool met, bool floor, double round_seconds, double elapsed) {
    rounds_ = round + 1;
    if (o_.monitor && o_.monitor->stop_rounds.load())
      reason_ = "interrupt";
    else if (o_.target_error > 0 && met)
      reason_ = "target";
    else if (floor)
      reason_ = "floor";
    else if (o_.time_limit > 0 && elapsed + round_seconds > o_.time_limit)
      reason_ = "time";
    else if (rounds_ >= std::numeric_limits<uint64_t>::max() / o_.photons)
      reason_ = "photons";
    publish(reason_.empty() ? rounds_ : 0);
    return !reason_.empty();
  }
  // A rank other than 0 of a shared solve (solve/rank_split.h) does as rank 0 decided.
  void follow(uint64_t round, bool done) {
    rounds_ = round + 1;
    if (done) reason_ = "ranks";
    publish(done ? 0 : rounds_);
  }
  uint64_t rounds() const { return rounds_; }
  const std::string& reason() const { return reason_; }

 private:
  // Monitor::rounds_done: the rounds a stop request would keep, 0 once none may follow.
  void publish(uint64_t rounds) const {
    if (o_.monitor) o_.monitor->rounds_done.store(rounds);
  }
  const Options& o_;
  uint64_t rounds_ = 1;
  std::string reason_;
};

// Whether the rounds cannot meet a target: the error more photons cannot lower (the floor: the
// discs' bias and the shadow rays' noise) is at or above it, and has held since the round of half
// as many photons, to within 15%. The bias is read from the estimates, so while their noise
// dominates it, it falls with that noise, to 0.71 of itself when the photons double; a real bias
// stays. Rounds whose error is not measured are not recorded.
class ErrorFloor {
 public:
  bool holds(uint64_t photons, double floor, double target);

 private:
  std::vector<std::pair<uint64_t, double>> seen_;  // (photons, floor) of the measured rounds
};

// A progress label: the phase, then the round (in rounds) and the pass of several ("tracing round 2 1/3").
std::string pass_label(const char* phase, uint64_t round, bool rounds, uint64_t pass, uint64_t passes);

// A pass's segments as traced, in light-group order with groups: group k's are
// [ends[k - 1], ends[k]) (from 0 for k = 0); without groups `ends` is empty.
struct TracedPass {
  Segments segs;
  std::vector<uint64_t> ends;
};

// One pass's photons into `pass`: pass p of K of round k traces photons
// k N + pass_photons(N, p, K) (common/counts.h), N = o.photons; every photon carries power in units
// of 1 / power_unit(N), a power of two, so that a run's photon powers differ from another's only
// by a power of two and sums of the same photons agree bit for bit after scaling.
// With `groups`, each group's photons in turn (TracedPass).
TraceStats trace_pass(const Tracer& tracer, const Options& o, uint64_t round, uint64_t pass, uint64_t passes,
                      TracedPass& into, const LightGroups* groups, const char* phase = "tracing");

// One pass's estimate into `sums` and, with groups (`groups` non-null and as many as the pass's),
// each group's part into its own sums (PassEstimator::add_pass_groups: the total's sums are the
// groups', so they add up to it exactly but for rounding).
void estimate_pass(PassEstimator& est, const TracedPass& pass, VertexSums& sums, std::vector<VertexSums>* groups,
                   PassCounters& pc, const std::string& label, ProgressSink progress);

// One round's passes (a run without --target-error or --time-limit is one round), traced then
// estimated; the sums add up over the passes and the rounds. Shared by ranks, this rank runs its
// own passes and keeps each one's sums apart; after each slot of K passes rank 0 adds them in
// pass order (solve/rank_split.h).
void run_passes(const Tracer& tracer, PassEstimator& est, const Options& o, uint64_t passes, uint64_t round,
                VertexSums& sums, std::vector<VertexSums>* groups, TracedPass& segs, PassCounters& pc, Solution& sol,
                RankSplit& split, const Logger& log);

// The counters of all passes, into the statistics.
void count_passes(const PassCounters& pc, const VertexSums& sums, Stats& st);

}  // namespace tpde
