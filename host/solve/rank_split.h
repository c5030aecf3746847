// A solve shared by ranks (tpde/ranks.h): which passes this rank runs (pass p of P on rank
// p mod K), and how their sums and counters meet on rank 0. The passes run in slots of K (slot j:
// passes jK .. jK + K - 1, one on each rank); after each slot every rank sends its pass's sums and
// counters to rank 0, which adds the sums in rank order, that is pass order: the same additions
// in the same order as one process running the P passes, so the same bits. A rank holds one
// pass's sums at a time, rank 0 one message at a time. Without ranks (or with one) every call is
// a no-op and the solve adds each pass as it goes, as it always has.
#pragma once
#include <cstdint>
#include <optional>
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
  // Pass p closes its slot: the merge follows it.
  bool closes_slot(uint64_t pass, uint64_t passes) const {
    return (pass + 1) % uint64_t(size_) == 0 || pass + 1 == passes;
  }
  // Rank 0's value on every rank (v itself without ranks).
  uint64_t agree(uint64_t v);
  // The sums of the pass this rank ran in the current slot, kept for the slot's merge, with its
  // light groups' (none without groups).
  void keep(uint64_t pass, VertexSums&& pass_sums, std::vector<VertexSums>&& group_sums = {});
  // After a slot (a collective): on rank 0, the slot's passes' sums added to `sums` in pass order,
  // and every rank's counters since the last merge (photons, segments, ...) added to `st` and
  // `pc`; the other ranks keep their own.
  // With light groups (`groups` non-null), each group's sums are added to its own alike.
  void merge_slot(VertexSums& sums, std::vector<VertexSums>* groups, Stats& st, PassCounters& pc);
  // At the end (a collective): each rank's trace and estimate seconds, into rank 0's statistics.
  void gather_seconds(Stats& st);

 private:
  Ranks* ranks_;
  int rank_ = 0, size_ = 1;
  std::optional<std::pair<uint64_t, VertexSums>> kept_;
  std::vector<VertexSums> kept_groups_;
  std::vector<uint64_t> counted_;  // the counters after the last merge
};

}  // namespace tpde
