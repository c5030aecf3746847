// The passes of a solve shared by ranks, and their merge on rank 0 in pass order (rank_split.h).
// A slot's message from a rank: its counters since the last merge, its pass index + 1 (0: no pass in
// this slot), then that pass's per-vertex arrays (VertexSums::arrays(), in their order), and its
// light groups' after them in group order, as raw bytes.
#include "solve/rank_split.h"

#include <cstring>
#include <optional>
#include <stdexcept>
#include <tuple>
#include <type_traits>

namespace tpde {
namespace {

using Bytes = std::vector<unsigned char>;

template <class T>
void put(Bytes& b, const std::vector<T>& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  const size_t at = b.size();
  b.resize(at + v.size() * sizeof(T));
  if (!v.empty()) std::memcpy(b.data() + at, v.data(), v.size() * sizeof(T));
}

template <class T>
void take(const Bytes& b, size_t& at, std::vector<T>& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  const size_t n = v.size() * sizeof(T);
  if (at + n > b.size()) throw std::runtime_error("ranks: a pass's sums arrived truncated");
  if (n) std::memcpy(v.data(), b.data() + at, n);
  at += n;
}

// The counters of the traced passes that add up over the ranks.
std::vector<uint64_t*> counters(Stats& st, PassCounters& pc) {
  return {&st.photons,
          &st.segments,
          &st.capped_photons,
          &st.escaped_segments,
          &st.local_segments,
          &st.local_escaped_segments,
          &st.distant_photons,
          &st.distant_missed_photons,
          &st.second_hits_skipped,
          &pc.binned_rays,
          &pc.dropped_copies};
}

}  // namespace

RankSplit::RankSplit(Ranks* ranks) : ranks_(ranks) {
  if (ranks_) rank_ = ranks_->rank(), size_ = ranks_->size();
}

uint64_t RankSplit::agree(uint64_t v) { return shared() ? ranks_->broadcast(v) : v; }

void RankSplit::keep(uint64_t pass, VertexSums&& pass_sums, std::vector<VertexSums>&& group_sums) {
  kept_.emplace(pass, std::move(pass_sums));
  kept_groups_ = std::move(group_sums);
}

void RankSplit::merge_slot(VertexSums& sums, std::vector<VertexSums>* groups, Stats& st, PassCounters& pc) {
  if (!shared()) return;
  const std::vector<uint64_t*> cs = counters(st, pc);
  if (counted_.empty()) counted_.assign(cs.size(), 0);
  // This rank's counters since the last merge, then its pass (index and sums) if it ran one.
  std::vector<uint64_t> head(cs.size() + 1);
  for (size_t i = 0; i < cs.size(); ++i) head[i] = *cs[i] - counted_[i];
  head[cs.size()] = kept_ ? kept_->first + 1 : 0;
  Bytes b;
  put(b, head);
  if (kept_) {
    const VertexSums& d = kept_->second;
    std::apply([&](const auto&... a) { (put(b, a), ...); }, d.arrays());
    for (const VertexSums& g : kept_groups_) std::apply([&](const auto&... a) { (put(b, a), ...); }, g.arrays());
    kept_.reset(), kept_groups_.clear();  // their memory goes before the message is sent
  }
  if (rank_ == 0)
    for (size_t i = 0; i < cs.size(); ++i) *cs[i] = counted_[i];
  std::optional<uint64_t> last;  // the pass added last, on rank 0
  // A pass's arrays as the ranks send them: the direction sums where the run has them (the
  // total's: a light group's have none).
  VertexSums d(rank_ == 0 ? sums.size() : 0, sums.directional()), dg(rank_ == 0 ? sums.size() : 0);
  ranks_->gather(b, [&](int, const Bytes& r) {
    std::vector<uint64_t> theirs(cs.size() + 1);
    size_t at = 0;
    take(r, at, theirs);
    for (size_t i = 0; i < cs.size(); ++i) *cs[i] += theirs[i];
    if (!theirs[cs.size()]) return;  // the round's last slot: this rank had no pass in it
    const uint64_t pass = theirs[cs.size()] - 1;
    if (last && pass <= *last) throw std::runtime_error("ranks: passes arrived out of order");
    last = pass;
    std::apply([&](auto&... a) { (take(r, at, a), ...); }, d.arrays());
    sums += d;
    for (size_t g = 0; groups && g < groups->size(); ++g) {
      std::apply([&](auto&... a) { (take(r, at, a), ...); }, dg.arrays());
      (*groups)[g] += dg;
    }
  });
  for (size_t i = 0; i < cs.size(); ++i) counted_[i] = *cs[i];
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
  st.rank_trace_seconds.clear(), st.rank_estimate_seconds.clear();
  ranks_->gather(b, [&](int, const Bytes& r) {
    std::vector<double> t(2);
    size_t at = 0;
    take(r, at, t);
    st.rank_trace_seconds.push_back(t[0]);
    st.rank_estimate_seconds.push_back(t[1]);
  });
}

}  // namespace tpde
