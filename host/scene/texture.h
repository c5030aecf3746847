// map_Kd textures: reading an image (PNG, JPEG and the other formats stb_image decodes), finding
// the file an MTL names (relative to the MTL, then case-insensitively), sRGB-to-linear decoding,
// bilinear sampling with wrapping at a texture coordinate, and the reflectance of each sample
// vertex: the texture averaged over the triangles around the vertex.
#pragma once
#include <array>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <tpde/sample_mesh.h>
#include <tpde/scene.h>

namespace tpde {

// Decodes an image file into a Texture (8-bit RGB, mean and grey flag filled in). Throws
// std::runtime_error with the decoder's reason when the file cannot be read or decoded.
Texture load_texture(const std::string& path);
// A texture from texels already in memory (width * height * 3 sRGB bytes); fills mean and grey.
Texture make_texture(int width, int height, std::vector<uint8_t> srgb, std::string path = "");

// The linear value of an 8-bit sRGB code (IEC 61966-2-1).
float srgb_to_linear(uint8_t code);

// The file an MTL's texture name refers to: `name` (backslashes read as slashes) relative to
// `mtl_dir` if it exists, else the path whose every component matches case-insensitively.
// Empty when there is none.
std::string resolve_texture_path(const std::filesystem::path& mtl_dir, const std::string& name);

// Bilinear between the four texel centres nearest (u, v), wrapping at the edges (the texture
// repeats), on a w x h image of 3 values per texel, row 0 at the top (v = 0 is the bottom row, as
// in OBJ); decode(value) gives each value's linear intensity. One arithmetic for every lookup:
// sample_texture on the sRGB bytes, the mip levels (texture_mips.h) on their floats.
template <class T, class Decode>
std::array<float, 3> bilinear_wrapped(int w, int h, const T* texels, float u, float v, Decode decode) {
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

// Linear RGB at texture coordinate (u, v): bilinear_wrapped on the texture's sRGB texels.
std::array<float, 3> sample_texture(const Texture& t, float u, float v);

// The reflectance rho of each sample vertex for B = pi Le + rho E: the material's (1 - transmit)
// times Kd, or for a textured material times the texture averaged over the sample triangles
// around the vertex, weighted by the vertex's linear hat function (its barycentric weight); a
// triangle covering many texels is sampled on a coarser mip level (at most 32^2 samples).
std::vector<std::array<float, 3>> vertex_reflectance(const Scene& scene, const SampleMesh& mesh);

// Per scene texture, 1 where a triangle of `mesh` is textured by it: the textures whose mip
// pyramids vertex_reflectance builds (and the memory plan counts).
std::vector<uint8_t> used_textures(const Scene& scene, const SampleMesh& mesh);

}  // namespace tpde
