/* The one platform shim of the shared estimator source (disc_math.h, estimate_vertex.h): the same
 * text compiles as OpenCL C for the kernels and as C++ for the CPU path.
 *  - TP_FN marks a shared function, TP_GLOBAL a pointer into device global memory (nothing in C++).
 *  - TP_NAMESPACE_BEGIN/END put everything in namespace tpde::dev on the C++ side, so that the
 *    OpenCL ABI types (uint4, int4, uint) never reach the global namespace; in OpenCL they vanish.
 *  - tp_make3 / tp_sqrt / ... are the few built-ins the math needs, spelled once for both.
 * On the C++ side, float3 and float4 are tpde's public vector types (include/tpde/types.h), which
 * have OpenCL's layouts. */
#ifndef TPDE_TP_PLATFORM_H
#define TPDE_TP_PLATFORM_H

#ifdef __OPENCL_C_VERSION__

#define TP_FN static inline
#define TP_GLOBAL __global
#define TP_NAMESPACE_BEGIN
#define TP_NAMESPACE_END
#define tp_make3(a, b, c) ((float3)((a), (b), (c)))
#define tp_make4(a, b, c, d) ((float4)((a), (b), (c), (d)))
#define tp_sqrt(x) sqrt(x)
#define tp_fabs(x) fabs(x)
#define tp_floor(x) floor(x)
#define tp_fmax(a, b) fmax((a), (b))
#define tp_acos(x) acos(x)
#define tp_as_uint(x) as_uint(x)
#define tp_as_float(x) as_float(x)

#else

#include <tpde/types.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#define TP_FN inline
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

inline float3 tp_make3(float x, float y, float z) { return float3{x, y, z}; }
inline float4 tp_make4(float x, float y, float z, float w) { return float4{x, y, z, w}; }
inline float tp_sqrt(float x) { return std::sqrt(x); }
inline float tp_fabs(float x) { return std::fabs(x); }
inline float tp_floor(float x) { return std::floor(x); }
inline float tp_fmax(float a, float b) { return a > b ? a : b; }
inline float tp_acos(float x) { return std::acos(x); }
inline uint tp_as_uint(float x) {
  uint u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}
inline float tp_as_float(uint x) {
  float f;
  std::memcpy(&f, &x, sizeof f);
  return f;
}

}  // namespace tpde::dev

#endif
#endif
