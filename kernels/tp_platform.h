/* The one platform shim of the shared estimator source (disc_math.h, estimate_vertex.h): the same
 * text compiles as OpenCL C for the kernels and as C++ for the CPU path.
 *  - TP_FN marks a shared function, TP_GLOBAL a pointer into device global memory (nothing in C++).
 *  - TP_NAMESPACE_BEGIN/END put everything in namespace tpde::dev on the C++ side, so that the
 *    OpenCL ABI types (uint4, int4, uint) never reach the global namespace; in OpenCL they vanish.
 *  - tp_make3 / tp_sqrt / ... are the few built-ins the math needs, spelled once for both.
 *  - tp_f8 / tp_i8 are vectors of TP_LANES floats / ints with elementwise arithmetic and
 *    comparisons that yield -1 (true) or 0 per lane: OpenCL's float8 / int8 in the kernels, GCC's
 *    vector extensions in C++ (the same operators, the same IEEE rounding per lane). tp_load8,
 *    tp_splat8, tp_select8, tp_sqrt8, tp_trunc8, tp_mask8, tp_any8, tp_lane8 and a few more are
 *    the operations the two spell differently.
 * On the C++ side, float3 and float4 are tpde's public vector types (include/tpde/types.h): float4
 * has OpenCL's layout, float3 does not (12 bytes against OpenCL's 16), so no buffer shared with
 * the kernels holds float3. */
#ifndef TPDE_TP_PLATFORM_H
#define TPDE_TP_PLATFORM_H

#ifdef __OPENCL_C_VERSION__

#define TP_FN static inline
#define TP_FN_INLINE static inline
/* A screen's crossings stay out of the screening loop, because inlined they make the loop body
 * bigger and PoCL's estimate slower (docs/performance.md, Tried and not kept). */
#define TP_FN_NOINLINE static __attribute__((noinline))
#define TP_GLOBAL __global
#define TP_NAMESPACE_BEGIN
#define TP_NAMESPACE_END
#define tp_make3(a, b, c) ((float3)((a), (b), (c)))
#define tp_make4(a, b, c, d) ((float4)((a), (b), (c), (d)))
#define tp_sqrt(x) sqrt(x)
#define tp_fabs(x) fabs(x)
#define tp_floor(x) floor(x)
#define tp_fmax(a, b) fmax((a), (b))
#define tp_fmin(a, b) fmin((a), (b))
#define tp_acos(x) acos(x)
#define tp_as_uint(x) as_uint(x)
#define tp_as_float(x) as_float(x)

#define TP_LANES 8
typedef float8 tp_f8;
typedef int8 tp_i8;
typedef uint8 tp_u8;
#define tp_load8(p, i) vload8(0, (p) + (i))
#define tp_loadu8(p, i) vload8(0, (p) + (i))
#define tp_splat8(x) ((float8)(x))
#define tp_splati8(x) ((int8)(x))
#define tp_splatu8(x) ((uint8)(x))
#define tp_select8(a, b, m) select((a), (b), (m))
#define tp_selecti8(a, b, m) select((a), (b), (m))
#define tp_fabs8(x) fabs(x)
#define tp_sqrt8(x) sqrt(x)
#define tp_trunc8(x) convert_int8(x)
#define tp_any8(m) any(m)
#define tp_iota8() ((int8)(0, 1, 2, 3, 4, 5, 6, 7))
TP_FN int tp_lane8(tp_i8 m, int k) { return ((int*)&m)[k]; }
TP_FN float tp_flane8(tp_f8 v, int k) { return ((float*)&v)[k]; }
/* Bit k set where lane k of m is (-1). OpenCL C has no movemask; spelled portably it is a
 * reduction over the lanes (about 8 instructions, a third of the screening loop's time on PoCL),
 * so where clang compiles for x86 with AVX (PoCL's CPU device) its movemask builtin does it. */
#if defined(__clang__) && defined(__x86_64__) && defined(__AVX__)
typedef float tp_v8sf __attribute__((vector_size(32)));
TP_FN uint tp_bits8(tp_i8 m) { return (uint)__builtin_ia32_movmskps256(__builtin_astype(m, tp_v8sf)); }
#else
TP_FN uint tp_bits8(tp_i8 m) {
  uint b = 0u;
  for (int k = 0; k < TP_LANES; ++k) b |= (uint)(((int*)&m)[k] & 1) << k;
  return b;
}
#endif
/* Lane k is -1 where bit k of b is set, else 0 (tp_bits8's inverse). */
TP_FN tp_i8 tp_mask8(uint b) { return ((tp_splati8((int)b) >> tp_iota8()) & tp_splati8(1)) != tp_splati8(0); }
/* The index of the lowest set bit of a non-zero x (OpenCL 1.2 has clz, not ctz). */
TP_FN int tp_ctz(uint x) { return 31 - (int)clz(x & (0u - x)); }

#else

#include <tpde/types.h>

#include <cmath>
#include <cstdint>
#include <cstring>

/* static: each C++ translation unit keeps its own copies, so that one compiled for AVX2 (the CPU
 * estimator's vector path) never lends its instructions to one compiled for the baseline. */
#define TP_FN static inline
/* Inlining hints for the C++ compilers: the visit of a tile entry goes into the tile loop (one
 * call per vertex and entry costs a prologue that saves many registers), a screen's crossings'
 * bookkeeping stays out of the screening loop (as on the OpenCL side, above). Not `cold`, because
 * a cold function is compiled for size and on a fine interior it runs often enough for its speed
 * to count. */
#define TP_FN_INLINE static inline __attribute__((always_inline))
#define TP_FN_NOINLINE static __attribute__((noinline))
#define TP_GLOBAL
#define TP_NAMESPACE_BEGIN namespace tpde::dev {
#define TP_NAMESPACE_END }

namespace tpde::dev {

using tpde::float3;
using tpde::float4;
typedef uint32_t uint;
typedef uint16_t ushort;
struct uint2 {
  uint x, y;
};
struct alignas(16) uint4 {
  uint x, y, z, w;
};
struct alignas(16) int4 {
  int x, y, z, w;
};

static inline float3 tp_make3(float x, float y, float z) { return float3{x, y, z}; }
static inline float4 tp_make4(float x, float y, float z, float w) { return float4{x, y, z, w}; }
static inline float tp_sqrt(float x) { return std::sqrt(x); }
static inline float tp_fabs(float x) { return std::fabs(x); }
static inline float tp_floor(float x) { return std::floor(x); }
static inline float tp_fmax(float a, float b) { return a > b ? a : b; }
static inline float tp_fmin(float a, float b) { return a < b ? a : b; }
static inline float tp_acos(float x) { return std::acos(x); }
static inline uint tp_as_uint(float x) {
  uint u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}
static inline float tp_as_float(uint x) {
  float f;
  std::memcpy(&f, &x, sizeof f);
  return f;
}

#define TP_LANES 8
typedef float tp_f8 __attribute__((vector_size(32)));
typedef int tp_i8 __attribute__((vector_size(32)));
typedef uint tp_u8 __attribute__((vector_size(32)));
static inline tp_f8 tp_load8(const float* p, uint i) {
  tp_f8 v;
  std::memcpy(&v, p + i, sizeof v);
  return v;
}
static inline tp_u8 tp_loadu8(const uint* p, uint i) {
  tp_u8 v;
  std::memcpy(&v, p + i, sizeof v);
  return v;
}
static inline tp_f8 tp_splat8(float x) { return tp_f8{x, x, x, x, x, x, x, x}; }
static inline tp_i8 tp_splati8(int x) { return tp_i8{x, x, x, x, x, x, x, x}; }
static inline tp_u8 tp_splatu8(uint x) { return tp_u8{x, x, x, x, x, x, x, x}; }
static inline tp_f8 tp_select8(tp_f8 a, tp_f8 b, tp_i8 m) { return m ? b : a; }
static inline tp_i8 tp_selecti8(tp_i8 a, tp_i8 b, tp_i8 m) { return m ? b : a; }
static inline tp_f8 tp_fabs8(tp_f8 x) { return reinterpret_cast<tp_f8>(reinterpret_cast<tp_i8>(x) & 0x7FFFFFFF); }
// Correctly rounded per lane, as std::sqrt (vsqrtps with AVX; GCC vectorizes the loop without errno).
static inline tp_f8 tp_sqrt8(tp_f8 x) {
  tp_f8 r;
  for (int k = 0; k < 8; ++k) r[k] = __builtin_sqrtf(x[k]);
  return r;
}
// Truncation toward zero, as a (int) cast per lane; callers keep the lanes in range.
static inline tp_i8 tp_trunc8(tp_f8 x) { return __builtin_convertvector(x, tp_i8); }
static inline int tp_any8(tp_i8 m) {
  int a = 0;
  for (int k = 0; k < TP_LANES; ++k) a |= m[k];
  return a != 0;
}
static inline tp_i8 tp_iota8() { return tp_i8{0, 1, 2, 3, 4, 5, 6, 7}; }
static inline int tp_lane8(tp_i8 m, int k) { return m[k]; }
static inline float tp_flane8(tp_f8 v, int k) { return v[k]; }
static inline uint tp_bits8(tp_i8 m) {
#ifdef __AVX__
  return uint(__builtin_ia32_movmskps256(reinterpret_cast<tp_f8>(m)));
#else
  uint b = 0u;
  for (int k = 0; k < TP_LANES; ++k) b |= uint(m[k] & 1) << k;
  return b;
#endif
}
static inline tp_i8 tp_mask8(uint b) { return ((tp_splati8(int(b)) >> tp_iota8()) & 1) != 0; }
static inline int tp_ctz(uint x) { return __builtin_ctz(x); }

}  // namespace tpde::dev

#endif
#endif
