// A mip pyramid of a texture in linear float, for integrating the texture over triangles that
// cover many texels with few samples. Each level halves the size (area-weighted box filter with
// repeat wrap, so every level keeps the texture's mean); level 0 is the Texture's own sRGB bytes.
#pragma once
#include <array>
#include <vector>

#include <tpde/scene.h>

namespace tpde {

class TextureMips {
 public:
  explicit TextureMips(const Texture& t);
  int levels() const { return int(levels_.size()) + 1; }  // level 0 included; the last is 1 x 1
  int width(int level) const { return level == 0 ? tex_->width : levels_[size_t(level) - 1].w; }
  int height(int level) const { return level == 0 ? tex_->height : levels_[size_t(level) - 1].h; }
  // Bilinear with wrapping at (u, v) on `level`, as sample_texture on level 0.
  std::array<float, 3> sample(int level, float u, float v) const;

 private:
  struct Level {
    int w = 0, h = 0;
    std::vector<float> rgb;  // w * h * 3 linear, row 0 at the top as in Texture::texels
  };
  const Texture* tex_;
  std::vector<Level> levels_;  // levels 1, 2, ...
};

}  // namespace tpde
