// The linear-float mip pyramid: each level from the one below by an area-weighted box filter
// (2 x 2 for even sizes; an odd size's spans take fractions of the texels they straddle), so the
// mean is kept exactly; bilinear, wrapping lookups on a level as sample_texture does on level 0.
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

TextureMips::TextureMips(const Texture& t) : tex_(&t) {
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
          row[i] += ty.w * (below ? below[at] : srgb_to_linear(t.texels[at]));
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

std::array<float, 3> TextureMips::sample(int level, float u, float v) const {
  if (level == 0) return sample_texture(*tex_, u, v);
  const Level& L = levels_[size_t(level) - 1];
  if (!std::isfinite(u)) u = 0.f;
  if (!std::isfinite(v)) v = 0.f;
  u -= std::floor(u);
  v -= std::floor(v);
  const float x = u * float(L.w) - 0.5f, y = (1.f - v) * float(L.h) - 0.5f;
  const float fx = std::floor(x), fy = std::floor(y), ax = x - fx, ay = y - fy;
  auto wrap = [](int i, int n) { return i < 0 ? i + n : (i >= n ? i - n : i); };
  const int x0 = wrap(int(fx), L.w), x1 = wrap(x0 + 1, L.w);
  const int y0 = wrap(int(fy), L.h), y1 = wrap(y0 + 1, L.h);
  const float* p00 = &L.rgb[(size_t(y0) * L.w + x0) * 3];
  const float* p10 = &L.rgb[(size_t(y0) * L.w + x1) * 3];
  const float* p01 = &L.rgb[(size_t(y1) * L.w + x0) * 3];
  const float* p11 = &L.rgb[(size_t(y1) * L.w + x1) * 3];
  std::array<float, 3> out;
  for (int c = 0; c < 3; ++c) {
    const float top = p00[c] * (1.f - ax) + p10[c] * ax;
    const float bottom = p01[c] * (1.f - ax) + p11[c] * ax;
    out[c] = top * (1.f - ay) + bottom * ay;
  }
  return out;
}

}  // namespace tpde
