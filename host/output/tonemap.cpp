// Exposure and sRGB encoding for PLY and glTF vertex colours and renders.
#include "output/tonemap.h"

#include <tpde/output.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "common/vec.h"

namespace tpde {

double auto_exposure(const std::vector<std::array<double, 3>>& values, const std::vector<double>& weights) {
  if (values.empty()) return 1.0;
  std::vector<double> lum(values.size());
  for (size_t i = 0; i < values.size(); ++i) lum[i] = luminance(values[i]);
  std::vector<size_t> order(values.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return lum[a] < lum[b]; });
  const double total = std::accumulate(weights.begin(), weights.end(), 0.0);
  double p = lum[order.back()];
  if (total > 0) {  // else (no area at all) the largest value
    double acc = 0;
    for (size_t i : order)
      if ((acc += weights[i]) >= 0.95 * total) {
        p = lum[i];
        break;
      }
  }
  if (!(p > 0)) p = lum[order.back()];
  return p > 0 && std::isfinite(p) ? 1.0 / p : 1.0;
}

double auto_exposure(const Scene& scene, const Solution& sol, bool irradiance) {
  const SampleMesh& m = sol.mesh;
  const auto& front = irradiance ? sol.irradiance : sol.radiosity;
  const auto& back = irradiance ? sol.irradiance_back : sol.radiosity_back;
  const std::vector<double> area = vertex_areas(m);
  std::vector<std::array<double, 3>> lit, all;  // non-emitting vertices set the exposure
  std::vector<double> lit_w, all_w;
  for (size_t v = 0; v < m.size(); ++v) {
    all.push_back(luminance(back[v]) > luminance(front[v]) ? back[v] : front[v]);
    all_w.push_back(area[v]);
    if (!scene.materials[m.material[v]].emits()) lit.push_back(all.back()), lit_w.push_back(area[v]);
  }
  // The percentile is of B (or E); the exposure multiplies radiance B / pi.
  return M_PI * (lit.empty() ? auto_exposure(all, all_w) : auto_exposure(lit, lit_w));
}

uint8_t srgb8(double x) {
  if (!(x > 0)) return 0;
  if (x >= 1) return 255;
  double s = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
  return uint8_t(std::lround(s * 255.0));
}

}  // namespace tpde
