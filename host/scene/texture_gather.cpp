// Bilinear lookups in bulk (texture_gather.h): a scalar loop over bilinear_wrapped, and an AVX2
// loop that does its arithmetic on eight lanes, the texels fetched by gathers. On sRGB bytes a
// lane gathers the 4 bytes at its texel (the 3 channels and the next texel's first), so a block
// that would read past the last texel's 3 bytes is looked up by the scalar loop instead.
#include "scene/texture_gather.h"

#include <cmath>
#include <limits>

#include "scene/texture.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define TPDE_GATHER_AVX2 1
#endif

namespace tpde {

void bilinear_lookups_scalar(const LevelTexels& L, const float* u, const float* v, size_t n, float* const x[3]) {
  auto put = [&](size_t q, const std::array<float, 3>& r) {
    for (int c = 0; c < 3; ++c) x[c][q] = r[size_t(c)];
  };
  if (L.srgb) {
    const float* lut = L.lut;
    for (size_t q = 0; q < n; ++q)
      put(q, bilinear_wrapped(L.w, L.h, L.srgb, u[q], v[q], [lut](uint8_t c) { return lut[c]; }));
  } else {
    for (size_t q = 0; q < n; ++q) put(q, bilinear_wrapped(L.w, L.h, L.rgb, u[q], v[q], [](float f) { return f; }));
  }
}

#ifdef TPDE_GATHER_AVX2
namespace {

// wrap(i, n) of bilinear_wrapped, per lane: i + n below 0, i - n from n.
__attribute__((target("avx2"))) inline __m256i wrap8(__m256i i, __m256i n) {
  const __m256i below = _mm256_cmpgt_epi32(_mm256_setzero_si256(), i);
  const __m256i above = _mm256_cmpgt_epi32(i, _mm256_sub_epi32(n, _mm256_set1_epi32(1)));
  return _mm256_sub_epi32(_mm256_add_epi32(i, _mm256_and_si256(below, n)), _mm256_and_si256(above, n));
}

// A coordinate's wrapped fraction: non-finite reads as 0, then c - floor(c).
__attribute__((target("avx2"))) inline __m256 fraction8(__m256 c) {
  const __m256 magnitude = _mm256_and_ps(c, _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff)));
  c = _mm256_and_ps(_mm256_cmp_ps(magnitude, _mm256_set1_ps(std::numeric_limits<float>::infinity()), _CMP_LT_OQ), c);
  return _mm256_sub_ps(c, _mm256_floor_ps(c));
}

// Lanes q .. q + 7; false where a byte gather would read past the texels (nothing written).
__attribute__((target("avx2"))) bool lookup8(const LevelTexels& L, const float* u_in, const float* v_in, size_t q,
                                             float* const x[3]) {
  const __m256 one = _mm256_set1_ps(1.f), half = _mm256_set1_ps(0.5f);
  const __m256i w = _mm256_set1_epi32(L.w), h = _mm256_set1_epi32(L.h), three = _mm256_set1_epi32(3);
  const __m256 u = fraction8(_mm256_loadu_ps(u_in + q)), v = fraction8(_mm256_loadu_ps(v_in + q));
  const __m256 px = _mm256_sub_ps(_mm256_mul_ps(u, _mm256_set1_ps(float(L.w))), half);
  const __m256 py = _mm256_sub_ps(_mm256_mul_ps(_mm256_sub_ps(one, v), _mm256_set1_ps(float(L.h))), half);
  const __m256 fx = _mm256_floor_ps(px), fy = _mm256_floor_ps(py);
  const __m256 ax = _mm256_sub_ps(px, fx), ay = _mm256_sub_ps(py, fy);
  const __m256i x0 = wrap8(_mm256_cvttps_epi32(fx), w), y0 = wrap8(_mm256_cvttps_epi32(fy), h);
  const __m256i x1 = wrap8(_mm256_add_epi32(x0, _mm256_set1_epi32(1)), w);
  const __m256i y1 = wrap8(_mm256_add_epi32(y0, _mm256_set1_epi32(1)), h);
  const __m256i r0 = _mm256_mullo_epi32(y0, w), r1 = _mm256_mullo_epi32(y1, w);
  const __m256i at[4] = {
      _mm256_mullo_epi32(_mm256_add_epi32(r0, x0), three), _mm256_mullo_epi32(_mm256_add_epi32(r0, x1), three),
      _mm256_mullo_epi32(_mm256_add_epi32(r1, x0), three), _mm256_mullo_epi32(_mm256_add_epi32(r1, x1), three)};
  __m256 d[4][3];  // corners 00, 10, 01, 11 by channel
  if (L.srgb) {
    const __m256i last = _mm256_set1_epi32(L.w * L.h * 3 - 4);  // the last offset with 4 bytes to read
    __m256i past = _mm256_setzero_si256();
    for (const __m256i& a : at) past = _mm256_or_si256(past, _mm256_cmpgt_epi32(a, last));
    if (!_mm256_testz_si256(past, past)) return false;
    const __m256i low = _mm256_set1_epi32(0xFF);
    for (int k = 0; k < 4; ++k) {
      const __m256i word = _mm256_i32gather_epi32(reinterpret_cast<const int*>(L.srgb), at[k], 1);
      for (int c = 0; c < 3; ++c)
        d[k][c] = _mm256_i32gather_ps(L.lut, _mm256_and_si256(_mm256_srli_epi32(word, 8 * c), low), 4);
    }
  } else {
    for (int k = 0; k < 4; ++k)
      for (int c = 0; c < 3; ++c) d[k][c] = _mm256_i32gather_ps(L.rgb + c, at[k], 4);
  }
  const __m256 bx = _mm256_sub_ps(one, ax), by = _mm256_sub_ps(one, ay);
  for (int c = 0; c < 3; ++c) {
    const __m256 top = _mm256_add_ps(_mm256_mul_ps(d[0][c], bx), _mm256_mul_ps(d[1][c], ax));
    const __m256 bottom = _mm256_add_ps(_mm256_mul_ps(d[2][c], bx), _mm256_mul_ps(d[3][c], ax));
    _mm256_storeu_ps(x[c] + q, _mm256_add_ps(_mm256_mul_ps(top, by), _mm256_mul_ps(bottom, ay)));
  }
  return true;
}

}  // namespace

bool bilinear_lookups_avx2(const LevelTexels& L, const float* u, const float* v, size_t n, float* const x[3]) {
  static const bool has_avx2 = __builtin_cpu_supports("avx2");
  // 32-bit offsets: levels of up to 2^31 values (a 26k x 26k texture) in lanes.
  if (!has_avx2 || double(L.w) * double(L.h) * 3.0 >= double(std::numeric_limits<int32_t>::max())) return false;
  size_t q = 0;
  for (; q + 8 <= n; q += 8)
    if (!lookup8(L, u, v, q, x)) {
      float* const at[3] = {x[0] + q, x[1] + q, x[2] + q};
      bilinear_lookups_scalar(L, u + q, v + q, 8, at);
    }
  float* const tail[3] = {x[0] + q, x[1] + q, x[2] + q};
  bilinear_lookups_scalar(L, u + q, v + q, n - q, tail);
  return true;
}
#else
bool bilinear_lookups_avx2(const LevelTexels&, const float*, const float*, size_t, float* const[3]) { return false; }
#endif

void bilinear_lookups(const LevelTexels& L, const float* u, const float* v, size_t n, float* const x[3]) {
  if (!bilinear_lookups_avx2(L, u, v, n, x)) bilinear_lookups_scalar(L, u, v, n, x);
}

}  // namespace tpde
