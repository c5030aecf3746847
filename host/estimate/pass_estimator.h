// The estimators as the solve sees them: each pass's segments go in, per-vertex sums accumulate
// (in sample-mesh order) over the passes. Two implementations: DiscEstimator (tpde: discs
// crossed by the paths, disc_estimator.h) and PhotonMapEstimator (impacts in a sphere,
// photon_map.h).
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <tuple>
#include <vector>

#include "common/huge_alloc.h"
#include "common/progress.h"
#include "estimate/side_sums.h"
#include "trace/segment.h"

namespace tpde {

// Sums over the passes, per sample vertex: each side's (side_sums.h) and the vertex's counters.
struct VertexSums {
  std::vector<SideSums> front, back;  // back: the crossings from behind (two-sided vertices)
  std::vector<uint64_t> cand;         // segments (impacts) tested
  std::vector<uint64_t> corrected;    // crossings that took the boundary correction's area
  // With --sh, each side's direction sums; empty otherwise (directional()). An empty one stays
  // empty through the operations below unless the other side of one has them.
  std::vector<DirSums> dir, dir_back;
  // Every array, in one order: what the constructor, the additions and the ranks' messages
  // (solve/rank_split.cpp) go through, so that a new one is listed here alone.
  auto arrays() { return std::tie(front, back, cand, corrected, dir, dir_back); }
  auto arrays() const { return std::tie(front, back, cand, corrected, dir, dir_back); }
  // The arrays' storage advised to use huge pages (common/huge_alloc.h), because zeroing them would
  // otherwise fault them in 4 KiB at a time on one core.
  explicit VertexSums(size_t n = 0, bool directions = false) {
    std::apply([n](auto&... a) { (assign_huge(a, n), ...); }, std::tie(front, back, cand, corrected));
    if (directions) assign_huge(dir, n), assign_huge(dir_back, n);
  }
  size_t size() const { return front.size(); }
  bool directional() const { return !dir.empty(); }
  // The direction sums, sized when they are not yet (an estimator with TP_DIRECTIONS adds to them).
  void make_directional() {
    if (dir.empty()) assign_huge(dir, size()), assign_huge(dir_back, size());
  }
  void drop_directions() { std::vector<DirSums>().swap(dir), std::vector<DirSums>().swap(dir_back); }
  const SideSums& side(size_t v, bool back_side) const { return back_side ? back[v] : front[v]; }

  // Adds `d` (as many vertices), vertex by vertex.
  VertexSums& operator+=(const VertexSums& d) {
    if (d.directional()) make_directional();
    zip(d, [](auto& a, const auto& b) {
      for (size_t v = 0; v < b.size(); ++v) a[v] += b[v];
    });
    return *this;
  }
  // Vertex j of `from` as vertex k.
  void set_vertex(size_t k, const VertexSums& from, size_t j) {
    if (from.directional()) make_directional();
    zip(from, [&](auto& a, const auto& b) {
      if (!b.empty()) a[k] = b[j];
    });
  }
  // The vertices of `more` after these (zero direction sums where one of the two has none).
  void append(const VertexSums& more) {
    const size_t n = size(), m = more.size();
    if (directional() || more.directional()) {
      make_directional();
      dir.resize(n), dir_back.resize(n);  // then more's, or zeros
    }
    zip(more, [](auto& a, const auto& b) { a.insert(a.end(), b.begin(), b.end()); });
    if (directional()) dir.resize(n + m), dir_back.resize(n + m);
  }

 private:
  // f(mine, theirs) for each pair of arrays.
  template <class F>
  void zip(const VertexSums& o, F&& f) {
    std::apply([&](auto&... a) { std::apply([&](const auto&... b) { (f(a, b), ...); }, o.arrays()); }, arrays());
  }
};

// What a pass cost and what it built.
struct PassCounters {
  double bucket_seconds = 0, pair_seconds = 0, estimate_seconds = 0;  // building buckets, pairing tiles
  double build_seconds() const { return bucket_seconds + pair_seconds; }
  uint64_t binned_rays = 0, bucket_bytes = 0, dropped_copies = 0;
  int patches_per_face = 0, slabs = 0;
  float cell_aspect = 0.f;  // the grid cells' height / width (frames.h)
};

class PassEstimator {
 public:
  virtual ~PassEstimator() = default;
  virtual std::string name() const = 0;  // the device, as --stats reports it
  // Adds one pass's estimate to `sums`. `label` names the pass in progress lines.
  virtual void add_pass(SegmentSpan segs, VertexSums& sums, PassCounters& counters, const std::string& label,
                        ProgressSink progress) = 0;
  // Adds one pass whose segments run group by group (group g holds [ends[g - 1], ends[g])) to
  // `sums` and to each group's. The total's sum, square sum and crossings are the groups' sums, so
  // that the groups add up to it exactly. This one estimates each group's segments on their own; an
  // estimator that can keep the groups apart in one walk does so.
  virtual void add_pass_groups(SegmentSpan segs, std::span<const uint64_t> ends, VertexSums& sums,
                               std::vector<VertexSums>& groups, PassCounters& counters, const std::string& label,
                               ProgressSink progress) {
    const size_t n = sums.size();
    VertexSums whole(n);
    for (size_t k = 0; k < groups.size(); ++k) {
      const uint64_t from = k ? ends[k - 1] : 0;
      if (ends[k] == from) continue;
      VertexSums own(n);
      add_pass(segs.subspan(size_t(from), size_t(ends[k] - from)), own, counters, label, progress);
      whole += own;
      own.drop_directions();  // the directions are the total's alone
      groups[k] += own;
    }
    // The pass's spread term is the square of its own sum, not the sum of its groups' squares.
    for (auto* side : {&whole.front, &whole.back})
      for (SideSums& s : *side)
        for (int c = 0; c < 3; ++c) s.pass_sq[c] = s.sum[c] * s.sum[c];
    sums += whole;
  }
  // The area each vertex's sum is divided by, front and back.
  virtual const std::vector<float>& disc_area() const = 0;
  virtual const std::vector<float>& disc_area_back() const = 0;
  // Each vertex's radius (of its disc, or the photon map's sphere).
  virtual const std::vector<float>& disc_radius() const = 0;
  // The local-linear fit's rows of the clipped sides (moment_fit.h), front or back; null when the
  // estimator has none (the photon map).
  virtual const std::vector<std::array<double, 3>>* fit_rows(bool /*back*/) const { return nullptr; }
  virtual size_t device_bytes() const { return 0; }
};

}  // namespace tpde
