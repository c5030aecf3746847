// Building the linear-float mip pyramid: each level from the one below by an area-weighted box
// filter (2 x 2 for even sizes; an odd size's spans take fractions of the texels they straddle),
// so the mean is kept exactly. (The lookups are inline in the header: the per-sample cost.)
#include "scene/texture_mips.h"

#include <algorithm>
#include <cmath>

#include "scene/texture.h"

namespace tpde {
namespace {

struct Tap {
  int src;
  float w;
};

// For each of the n / 2 (at least 1) output texels, the input texels under its span and their
// weights (overlap / span, summing to 1).
std::vector<std::vector<Tap>> spans(int n) {
  const int m = std::max(1, n / 2);
  std::vector<std::vector<Tap>> out(static_cast<size_t>(m));
  const double r = double(n) / m;
  for (int i = 0; i < m; ++i) {
    const double lo = i * r, hi = (i + 1) * r;
    for (int j = int(std::floor(lo)); j < std::min(n, int(std::ceil(hi))); ++j) {
      const double overlap = std::min(hi, j + 1.0) - std::max(lo, double(j));
      if (overlap > 0) out[size_t(i)].push_back({j, float(overlap / r)});
    }
  }
  return out;
}

}  // namespace

uint64_t TextureMips::bytes(int width, int height) {
  uint64_t total = 0;
  uint64_t w = uint64_t(std::max(width, 1)), h = uint64_t(std::max(height, 1));
  while (w > 1 || h > 1) {
    w = std::max<uint64_t>(1, w / 2), h = std::max<uint64_t>(1, h / 2);  // as spans() halves
    total += w * h * 3 * sizeof(float);
  }
  return total;
}

TextureMips::TextureMips(const Texture& t) : tex_(&t) {
  for (int i = 0; i < 256; ++i) lut_[size_t(i)] = srgb_to_linear(uint8_t(i));
  int w = t.width, h = t.height;
  const float* below = nullptr;  // the level below as floats; null for level 0 (sRGB bytes)
  while (w > 1 || h > 1) {
    const auto xs = spans(w), ys = spans(h);
    Level L;
    L.w = int(xs.size()), L.h = int(ys.size());
    L.rgb.assign(size_t(L.w) * L.h * 3, 0.f);
    std::vector<float> row(size_t(w) * 3);
    for (int y = 0; y < L.h; ++y) {
      std::fill(row.begin(), row.end(), 0.f);
      for (const Tap& ty : ys[size_t(y)])
        for (size_t i = 0; i < row.size(); ++i) {
          const size_t at = size_t(ty.src) * w * 3 + i;
          row[i] += ty.w * (below ? below[at] : lut_[t.texels[at]]);
        }
      float* out = &L.rgb[size_t(y) * L.w * 3];
      for (int x = 0; x < L.w; ++x)
        for (const Tap& tx : xs[size_t(x)])
          for (int c = 0; c < 3; ++c) out[x * 3 + c] += tx.w * row[size_t(tx.src) * 3 + c];
    }
    w = L.w, h = L.h;
    levels_.push_back(std::move(L));
    below = levels_.back().rgb.data();
  }
}

}  // namespace tpde
