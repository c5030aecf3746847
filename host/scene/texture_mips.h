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

#include "scene/texture.h"
#include "scene/texture_gather.h"

namespace tpde {

class TextureMips {
 public:
  explicit TextureMips(const Texture& t);
  // The bytes the levels above 0 of a width x height texture hold (about 4 per texel).
  static uint64_t bytes(int width, int height);
  int levels() const { return int(levels_.size()) + 1; }  // level 0 included; the last is 1 x 1
  int width(int level) const { return level == 0 ? tex_->width : levels_[size_t(level) - 1].w; }
  int height(int level) const { return level == 0 ? tex_->height : levels_[size_t(level) - 1].h; }
  // The level's texels, for lookups in bulk (texture_gather.h: the bilinear lookup with wrapping,
  // the same arithmetic as sample_texture on level 0).
  LevelTexels texels(int level) const {
    if (level == 0) return {tex_->width, tex_->height, tex_->texels.data(), lut_.data(), nullptr};
    const Level& L = levels_[size_t(level) - 1];
    return {L.w, L.h, nullptr, nullptr, L.rgb.data()};
  }
  // One such lookup.
  std::array<float, 3> sample(int level, float u, float v) const {
    std::array<float, 3> out;
    float* const x[3] = {&out[0], &out[1], &out[2]};
    bilinear_lookups_scalar(texels(level), &u, &v, 1, x);
    return out;
  }

 private:
  struct Level {
    int w = 0, h = 0;
    std::vector<float> rgb;  // w * h * 3 linear, row 0 at the top as in Texture::texels
  };
  const Texture* tex_;
  std::array<float, 256> lut_;  // srgb_to_linear, at hand
  std::vector<Level> levels_;   // levels 1, 2, ...
};

}  // namespace tpde
