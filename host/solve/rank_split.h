// A solve shared by ranks (tpde/ranks.h): which passes this rank runs (pass p of P on rank
// p mod K), and how their sums and counters meet on rank 0. Each pass's sums are kept apart on the
// rank that ran it and rank 0 adds them to the run's sums in pass order, one slot of K passes
// (passes jK .. jK + K - 1, gathered in rank order) at a time: the same additions in the same
// order as one process running the P passes, so the same bits. Without ranks (or with one) every
// call is a no-op and the solve adds each pass as it goes, as it always has.
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include <tpde/ranks.h>
#include <tpde/solution.h>

#include "estimate/pass_estimator.h"

namespace tpde {

class RankSplit {
 public:
  explicit RankSplit(Ranks* ranks);
  bool shared() const { return size_ > 1; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool runs(uint64_t pass) const { return pass % uint64_t(size_) == uint64_t(rank_); }
  // Rank 0's value on every rank (v itself without ranks).
  uint64_t agree(uint64_t v);
  // The sums of a pass this rank ran, kept for the round's merge.
  void keep(uint64_t pass, VertexSums&& pass_sums);
  // After a round of `passes` passes (a collective): on rank 0, every pass's sums added to `sums`
  // in pass order, and the counters of the round's passes (photons, segments, ...) of every rank
  // added to `st` and `pc`; the other ranks keep their own.
  void merge_round(uint64_t passes, VertexSums& sums, Stats& st, PassCounters& pc);
  // At the end (a collective): each rank's trace and estimate seconds, into rank 0's statistics.
  void gather_seconds(Stats& st);

 private:
  Ranks* ranks_;
  int rank_ = 0, size_ = 1;
  std::vector<std::pair<uint64_t, VertexSums>> kept_;
  std::vector<uint64_t> counted_;  // the counters after the last merge
};

}  // namespace tpde
