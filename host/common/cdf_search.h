// Inverse-CDF look-ups through a guide table: for a cumulative array, the same index as
// std::upper_bound, in about one probe instead of log2(n) cache misses (Chen and Asau's guide
// table). The photons choose their emitting triangle this way (trace/emitters.cpp), once per
// photon, where a light of many triangles (the throughput room's ceiling) makes a binary search
// cost a share of the run.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace tpde {

class CdfSearch {
 public:
  CdfSearch() = default;
  // cdf: non-decreasing, its last entry the total (> 0 unless empty).
  explicit CdfSearch(std::vector<double> cdf) : cdf_(std::move(cdf)) {
    if (cdf_.empty() || !(cdf_.back() > 0)) return;
    const size_t g = std::min<size_t>(cdf_.size(), size_t(1) << 22);
    scale_ = double(g) / cdf_.back();
    if (!std::isfinite(scale_) || !std::isfinite(cdf_.back())) return;  // the plain search
    guide_.resize(g + 1);
    // guide_[k]: the first index whose entry exceeds the cell's lower edge k * total / g.
    for (size_t k = 0; k <= g; ++k)
      guide_[k] = uint32_t(std::upper_bound(cdf_.begin(), cdf_.end(), double(k) / scale_) - cdf_.begin());
  }
  // The first index i with cdf[i] > u (cdf.size() if none): std::upper_bound's answer, exactly.
  size_t upper_bound(double u) const {
    const double x = u * scale_;
    if (!guide_.empty() && x >= 0) {  // not NaN nor negative
      const size_t g = guide_.size() - 1;
      const size_t k = std::min(g - 1, size_t(std::min(x, double(g))));
      const size_t lo = guide_[k], hi = guide_[k + 1];
      // The answer lies in [lo, hi] when every entry before lo is at most u and entry hi (if any)
      // exceeds it: so it does unless the cell's edges rounded against u, left to the plain search.
      if (lo <= hi && (lo == 0 || !(cdf_[lo - 1] > u)) && (hi == cdf_.size() || cdf_[hi] > u))
        return size_t(std::upper_bound(cdf_.begin() + lo, cdf_.begin() + hi, u) - cdf_.begin());
    }
    return size_t(std::upper_bound(cdf_.begin(), cdf_.end(), u) - cdf_.begin());
  }
  const std::vector<double>& cdf() const { return cdf_; }

 private:
  std::vector<double> cdf_;
  std::vector<uint32_t> guide_;
  double scale_ = 0;
};

}  // namespace tpde
