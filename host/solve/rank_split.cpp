// The passes of a solve shared by ranks, and their merge on rank 0 in pass order (rank_split.h).
// A pass's sums travel as raw bytes: the pass index, then its per-vertex arrays.
#include "solve/rank_split.h"

#include <cstring>
#include <stdexcept>

namespace tpde {
namespace {

using Bytes = std::vector<unsigned char>;

template <class T>
void put(Bytes& b, const std::vector<T>& v) {
  const size_t at = b.size();
  b.resize(at + v.size() * sizeof(T));
  if (!v.empty()) std::memcpy(b.data() + at, v.data(), v.size() * sizeof(T));
}

template <class T>
void take(const Bytes& b, size_t& at, std::vector<T>& v) {
  const size_t n = v.size() * sizeof(T);
  if (at + n > b.size()) throw std::runtime_error("ranks: a pass's sums arrived truncated");
  if (n) std::memcpy(v.data(), b.data() + at, n);
  at += n;
}

// The counters of the traced passes that add up over the ranks.
std::vector<uint64_t*> counters(Stats& st, PassCounters& pc) {
  return {&st.photons,        &st.segments,          &st.capped_photons,         &st.escaped_segments,
          &st.local_segments, &st.local_escaped_segments, &st.distant_photons, &st.distant_missed_photons,
          &st.second_hits_skipped, &pc.binned_rays, &pc.dropped_copies};
}

void add(VertexSums& to, const VertexSums& d) {
  for (size_t v = 0; v < to.size(); ++v) {
    for (int c = 0; c < 3; ++c) {
      to.sum[v][c] += d.sum[v][c], to.sum_back[v][c] += d.sum_back[v][c];
      to.sq[v][c] += d.sq[v][c], to.sq_back[v][c] += d.sq_back[v][c];
    }
    to.hits[v] += d.hits[v], to.hits_back[v] += d.hits_back[v];
    to.cand[v] += d.cand[v], to.corrected[v] += d.corrected[v];
  }
}

}  // namespace

RankSplit::RankSplit(Ranks* ranks) : ranks_(ranks) {
  if (ranks_) rank_ = ranks_->rank(), size_ = ranks_->size();
}

uint64_t RankSplit::agree(uint64_t v) { return shared() ? ranks_->broadcast(v) : v; }

void RankSplit::keep(uint64_t pass, VertexSums&& pass_sums) { kept_.emplace_back(pass, std::move(pass_sums)); }

void RankSplit::merge_round(uint64_t passes, VertexSums& sums, Stats& st, PassCounters& pc) {
  if (!shared()) return;
  const std::vector<uint64_t*> cs = counters(st, pc);
  if (counted_.empty()) counted_.assign(cs.size(), 0);
  // The round's counters of this rank, gathered first.
  std::vector<uint64_t> mine(cs.size());
  for (size_t i = 0; i < cs.size(); ++i) mine[i] = *cs[i] - counted_[i];
  Bytes b;
  put(b, mine);
  const auto all = ranks_->gather(b);
  if (rank_ == 0) {
    for (size_t i = 0; i < cs.size(); ++i) *cs[i] = counted_[i];
    for (const Bytes& r : all) {
      std::vector<uint64_t> theirs(cs.size());
      size_t at = 0;
      take(r, at, theirs);
      for (size_t i = 0; i < cs.size(); ++i) *cs[i] += theirs[i];
    }
  }
  for (size_t i = 0; i < cs.size(); ++i) counted_[i] = *cs[i];
  // Then the sums, one slot of K passes at a time: rank r's j-th pass of the round is pass jK + r,
  // so rank order within a slot is pass order.
  const size_t n = sums.size();
  const uint64_t slots = passes / uint64_t(size_) + (passes % uint64_t(size_) != 0);
  size_t next = 0;
  for (uint64_t j = 0; j < slots; ++j) {
    Bytes mine_sums;
    if (next < kept_.size() && kept_[next].first == j * uint64_t(size_) + uint64_t(rank_)) {
      const VertexSums& d = kept_[next].second;
      put(mine_sums, std::vector<uint64_t>{kept_[next].first});
      put(mine_sums, d.sum), put(mine_sums, d.sum_back), put(mine_sums, d.sq), put(mine_sums, d.sq_back);
      put(mine_sums, d.hits), put(mine_sums, d.hits_back), put(mine_sums, d.cand), put(mine_sums, d.corrected);
      kept_[next].second = VertexSums();  // sent: its memory goes
      ++next;
    }
    const auto got = ranks_->gather(mine_sums);
    if (rank_ != 0) continue;
    VertexSums d(n);
    for (size_t r = 0; r < got.size(); ++r) {
      if (got[r].empty()) continue;  // the round's last slot: this rank had no pass in it
      std::vector<uint64_t> pass(1);
      size_t at = 0;
      take(got[r], at, pass);
      if (pass[0] != j * uint64_t(size_) + r) throw std::runtime_error("ranks: passes arrived out of order");
      take(got[r], at, d.sum), take(got[r], at, d.sum_back), take(got[r], at, d.sq), take(got[r], at, d.sq_back);
      take(got[r], at, d.hits), take(got[r], at, d.hits_back), take(got[r], at, d.cand), take(got[r], at, d.corrected);
      add(sums, d);
    }
  }
  kept_.clear();
}

void RankSplit::gather_seconds(Stats& st) {
  st.ranks = uint64_t(size_);
  if (!shared()) {
    st.rank_trace_seconds = {st.trace_seconds};
    st.rank_estimate_seconds = {st.estimate_seconds};
    return;
  }
  Bytes b;
  put(b, std::vector<double>{st.trace_seconds, st.estimate_seconds});
  const auto all = ranks_->gather(b);
  st.rank_trace_seconds.clear(), st.rank_estimate_seconds.clear();
  for (const Bytes& r : all) {
    std::vector<double> t(2);
    size_t at = 0;
    take(r, at, t);
    st.rank_trace_seconds.push_back(t[0]);
    st.rank_estimate_seconds.push_back(t[1]);
  }
}

}  // namespace tpde
