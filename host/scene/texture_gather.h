// Many bilinear lookups on one texture level at once: the per-sample cost of the vertices'
// texture averages (vertex_reflectance), 120 M lookups on a 250k-vertex Sponza. Eight lanes at a
// time with AVX2 gathers where the CPU has them, else one at a time; either way each lookup does
// bilinear_wrapped's float operations in its order (the build contracts none), so the values are
// the same bytes as bilinear_wrapped's on any CPU.
#pragma once
#include <cstddef>
#include <cstdint>

namespace tpde {

// One level's texels, w x h of 3 values, row 0 at the top: sRGB bytes decoded by lut (level 0),
// or linear floats.
struct LevelTexels {
  int w = 0, h = 0;
  const uint8_t* srgb = nullptr;  // with lut; or
  const float* lut = nullptr;     // 256 linear values
  const float* rgb = nullptr;     // linear
};

// x[c][q] = bilinear_wrapped(L, u[q], v[q])[c] for q < n.
void bilinear_lookups(const LevelTexels& L, const float* u, const float* v, size_t n, float* const x[3]);
// The same one lookup at a time, and eight at a time (false, with nothing written, where the CPU
// lacks AVX2, off x86, or for a level of 2^31 values or more, beyond 32-bit lane offsets): for the
// tests that hold them to bilinear_wrapped.
void bilinear_lookups_scalar(const LevelTexels& L, const float* u, const float* v, size_t n, float* const x[3]);
bool bilinear_lookups_avx2(const LevelTexels& L, const float* u, const float* v, size_t n, float* const x[3]);

}  // namespace tpde
