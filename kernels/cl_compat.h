/* C++ stand-ins for the handful of OpenCL C types and qualifiers that the shared kernel math
 * (disc_math.h, estimate_vertex.h) uses, so the very same source compiles as C++ for the CPU path.
 * Never included by the OpenCL build: cmake/embed_kernels.cmake leaves it out. */
#ifndef TPDE_CL_COMPAT_H
#define TPDE_CL_COMPAT_H
#ifndef __OPENCL_C_VERSION__
#include <cmath>
#include <cstdint>
#include <cstring>

#define __global
#define __constant const
#define TP_FN static inline

typedef uint32_t uint;
typedef uint16_t ushort;

struct float3 { float x, y, z; };
struct alignas(16) float4 { float x, y, z, w; };
struct uint2 { uint x, y; };
struct alignas(16) uint4 { uint x, y, z, w; };
struct alignas(16) int4 { int x, y, z, w; };

static inline float3 tp_make3(float x, float y, float z) { return float3{x, y, z}; }
static inline float4 tp_make4(float x, float y, float z, float w) { return float4{x, y, z, w}; }
static inline float tp_sqrt(float x) { return std::sqrt(x); }
static inline float tp_fabs(float x) { return std::fabs(x); }
static inline float tp_floor(float x) { return std::floor(x); }
static inline float tp_fmax(float a, float b) { return a > b ? a : b; }
static inline float tp_acos(float x) { return std::acos(x); }
static inline uint tp_as_uint(float x) {
  uint u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}
#endif
#endif
