// A mip pyramid of a texture in linear float, for integrating the texture over triangles that
// cover many texels with few samples. Each level halves the size (an area-weighted box filter,
// odd sizes included, so every level keeps the texture's mean; lookups wrap, the filter needs
// not); level 0 is the Texture's own sRGB bytes.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <tpde/scene.h>

namespace tpde {

class TextureMips {
 public:
  explicit TextureMips(const Texture& t);
  int levels() const { return int(levels_.size()) + 1; }  // level 0 included; the last is 1 x 1
  int width(int level) const { return level == 0 ? tex_->width : levels_[size_t(level) - 1].w; }
  int height(int level) const { return level == 0 ? tex_->height : levels_[size_t(level) - 1].h; }
  // Bilinear with wrapping at (u, v) on `level`, as sample_texture (the same arithmetic) on level 0.
  std::array<float, 3> sample(int level, float u, float v) const {
    if (level == 0) return bilinear(tex_->width, tex_->height, tex_->texels.data(), u, v, [&](uint8_t c) { return lut_[c]; });
    const Level& L = levels_[size_t(level) - 1];
    return bilinear(L.w, L.h, L.rgb.data(), u, v, [](float x) { return x; });
  }

 private:
  struct Level {
    int w = 0, h = 0;
    std::vector<float> rgb;  // w * h * 3 linear, row 0 at the top as in Texture::texels
  };
  template <class T, class Decode>
  static std::array<float, 3> bilinear(int w, int h, const T* texels, float u, float v, Decode decode) {
    if (!std::isfinite(u)) u = 0.f;
    if (!std::isfinite(v)) v = 0.f;
    u -= std::floor(u);
    v -= std::floor(v);
    const float x = u * float(w) - 0.5f, y = (1.f - v) * float(h) - 0.5f;
    const float fx = std::floor(x), fy = std::floor(y), ax = x - fx, ay = y - fy;
    auto wrap = [](int i, int n) { return i < 0 ? i + n : (i >= n ? i - n : i); };
    const int x0 = wrap(int(fx), w), x1 = wrap(x0 + 1, w);
    const int y0 = wrap(int(fy), h), y1 = wrap(y0 + 1, h);
    const T* p00 = &texels[(size_t(y0) * w + x0) * 3];
    const T* p10 = &texels[(size_t(y0) * w + x1) * 3];
    const T* p01 = &texels[(size_t(y1) * w + x0) * 3];
    const T* p11 = &texels[(size_t(y1) * w + x1) * 3];
    std::array<float, 3> out;
    for (int c = 0; c < 3; ++c) {
      const float top = decode(p00[c]) * (1.f - ax) + decode(p10[c]) * ax;
      const float bottom = decode(p01[c]) * (1.f - ax) + decode(p11[c]) * ax;
      out[c] = top * (1.f - ay) + bottom * ay;
    }
    return out;
  }
  const Texture* tex_;
  std::array<float, 256> lut_;  // srgb_to_linear, at hand
  std::vector<Level> levels_;   // levels 1, 2, ...
};

}  // namespace tpde
