// Exposure and sRGB encoding for PLY vertex colours (and renders).
#include "output/tonemap.h"

#include <algorithm>
#include <cmath>

namespace tpde {

double auto_exposure(const std::vector<std::array<double, 3>>& values) {
  std::vector<double> lum;
  lum.reserve(values.size());
  for (const auto& v : values) lum.push_back(0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2]);
  if (lum.empty()) return 1.0;
  size_t k = std::min(lum.size() - 1, size_t(0.95 * double(lum.size())));
  std::nth_element(lum.begin(), lum.begin() + k, lum.end());
  double p = lum[k];
  if (!(p > 0)) p = *std::max_element(lum.begin(), lum.end());
  return p > 0 && std::isfinite(p) ? 1.0 / p : 1.0;
}

uint8_t srgb8(double x) {
  if (!(x > 0)) return 0;
  if (x >= 1) return 255;
  double s = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
  return uint8_t(std::lround(s * 255.0));
}

}  // namespace tpde
