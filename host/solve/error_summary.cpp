// The error a solution reports and --target-error asks for: area-weighted quantiles and RMS of the
// per-vertex-side relative errors, outliers counted apart (include/tpde/solution.h says which
// sides count).
#include <algorithm>
#include <cmath>
#include <map>

#include <tpde/solution.h>

namespace tpde {
namespace {

double norm(const std::array<double, 3>& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

struct Side {
  double e, noise, bias, area;
  uint32_t mesh;
  double rel() const { return std::hypot(noise, bias) / e; }
};

// The q-quantile of sides sorted by relative error, each weighing its area.
double quantile(const std::vector<Side>& sorted, double total_area, double q) {
  double below = 0;
  for (const Side& s : sorted) {
    below += s.area;
    if (below >= q * total_area) return s.rel();
  }
  return sorted.back().rel();
}

}  // namespace

ErrorSummary error_summary(const Solution& s) {
  return error_summary(s, s.irradiance_stderr, s.irradiance_stderr_back);
}

ErrorSummary error_summary(const Solution& s, const std::vector<std::array<double, 3>>& noise,
                           const std::vector<std::array<double, 3>>& noise_back) {
  const std::vector<double> area = vertex_areas(s.mesh);
  auto norm_of = [](const std::vector<std::array<double, 3>>& a, size_t v) { return a.empty() ? 0.0 : norm(a[v]); };
  std::vector<Side> sides;
  sides.reserve(s.irradiance.size());
  double weighted = 0, total = 0;
  for (size_t v = 0; v < s.irradiance.size(); ++v) {
    if (!(area[v] > 0)) continue;
    const uint32_t mesh = s.mesh.mesh.empty() ? 0 : s.mesh.mesh[v];
    sides.push_back({norm(s.irradiance[v]), norm_of(noise, v), norm_of(s.irradiance_bias, v), area[v], mesh});
    if (!s.two_sided.empty() && s.two_sided[v])
      sides.push_back(
          {norm(s.irradiance_back[v]), norm_of(noise_back, v), norm_of(s.irradiance_bias_back, v), area[v], mesh});
  }
  for (const Side& d : sides) weighted += d.e * d.area, total += d.area;
  ErrorSummary out;
  if (sides.empty() || !(weighted > 0)) return out;
  const double floor = 0.01 * weighted / total;
  std::vector<Side> kept;
  std::map<uint32_t, ErrorOutliers> by_mesh;
  double counted_area = 0, outlier_area = 0;
  for (const Side& d : sides) {
    if (!(d.e >= floor && d.e > 0)) continue;
    ++out.sides;
    counted_area += d.area;
    out.max = std::max(out.max, d.rel());
    if (d.rel() > kOutlierError) {
      ErrorOutliers& o = by_mesh[d.mesh];
      o.mesh = d.mesh, ++o.sides, o.area += d.area;
      ++out.outliers, outlier_area += d.area;
    } else {
      kept.push_back(d);
    }
  }
  if (out.sides == 0) return out;
  out.outlier_area = outlier_area / counted_area;
  for (auto& [mesh, o] : by_mesh) {
    o.area /= counted_area;
    out.outlier_meshes.push_back(o);
  }
  std::sort(out.outlier_meshes.begin(), out.outlier_meshes.end(), [](const ErrorOutliers& a, const ErrorOutliers& b) {
    return a.area > b.area || (a.area == b.area && a.mesh < b.mesh);
  });
  if (kept.empty()) {
    out.rms = out.p50 = out.p90 = out.p99 = out.max;
    return out;
  }
  std::sort(kept.begin(), kept.end(), [](const Side& a, const Side& b) { return a.rel() < b.rel(); });
  double kept_area = 0, sq = 0, noise_sq = 0, bias_sq = 0;
  for (const Side& d : kept) {
    kept_area += d.area, sq += d.area * d.rel() * d.rel();
    noise_sq += d.area * (d.noise / d.e) * (d.noise / d.e), bias_sq += d.area * (d.bias / d.e) * (d.bias / d.e);
  }
  out.rms = std::sqrt(sq / kept_area);
  out.rms_noise = std::sqrt(noise_sq / kept_area), out.rms_bias = std::sqrt(bias_sq / kept_area);
  out.p50 = quantile(kept, kept_area, 0.5);
  out.p90 = quantile(kept, kept_area, 0.9);
  out.p99 = quantile(kept, kept_area, 0.99);
  return out;
}

}  // namespace tpde
