// map_Kd textures: reading an image (PNG, JPEG and the other formats stb_image decodes), finding
// the file an MTL names (relative to the MTL, then case-insensitively), sRGB-to-linear decoding,
// bilinear sampling with wrapping at a texture coordinate, and the reflectance of each sample
// vertex: the texture averaged over the triangles around the vertex.
#pragma once
#include <array>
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

// Linear RGB at texture coordinate (u, v): bilinear between the four nearest texel centres,
// wrapping at the edges (the texture repeats); v = 0 is the bottom row of the image, as in OBJ.
std::array<float, 3> sample_texture(const Texture& t, float u, float v);

// The reflectance rho of each sample vertex for B = pi Le + rho E: the material's (1 - transmit)
// times Kd, or for a textured material times the texture averaged over the sample triangles
// around the vertex, weighted by the vertex's linear hat function (its barycentric weight); a
// triangle covering many texels is sampled on a coarser mip level (at most 32^2 samples).
std::vector<std::array<float, 3>> vertex_reflectance(const Scene& scene, const SampleMesh& mesh);

}  // namespace tpde
