// The error a solution reports and --target-error asks for: the root mean square and quantiles of
// the per-vertex-side relative standard errors (include/tpde/solution.h says which sides count).
#include <algorithm>
#include <cmath>

#include <tpde/solution.h>

namespace tpde {
namespace {

double norm(const std::array<double, 3>& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

// The q-quantile of sorted values (nearest rank).
double quantile(const std::vector<double>& sorted, double q) {
  const size_t i = size_t(std::ceil(q * double(sorted.size())));
  return sorted[std::min(sorted.size() - 1, i > 0 ? i - 1 : 0)];
}

}  // namespace

ErrorSummary error_summary(const Solution& s) {
  struct Side {
    double e, sigma;
  };
  std::vector<Side> sides;
  sides.reserve(s.irradiance.size());
  double total = 0;
  for (size_t v = 0; v < s.irradiance.size(); ++v) {
    sides.push_back({norm(s.irradiance[v]), norm(s.irradiance_stderr[v])});
    if (!s.two_sided.empty() && s.two_sided[v]) sides.push_back({norm(s.irradiance_back[v]), norm(s.irradiance_stderr_back[v])});
  }
  for (const Side& d : sides) total += d.e;
  ErrorSummary out;
  if (sides.empty() || !(total > 0)) return out;
  const double floor = 0.01 * total / double(sides.size());
  std::vector<double> rel;
  double sq = 0;
  for (const Side& d : sides)
    if (d.e >= floor && d.e > 0) rel.push_back(d.sigma / d.e), sq += rel.back() * rel.back();
  if (rel.empty()) return out;
  std::sort(rel.begin(), rel.end());
  out.sides = rel.size();
  out.rms = std::sqrt(sq / double(rel.size()));
  out.p50 = quantile(rel, 0.5);
  out.p90 = quantile(rel, 0.9);
  out.p99 = quantile(rel, 0.99);
  out.max = rel.back();
  return out;
}

}  // namespace tpde
