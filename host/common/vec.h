// Host-side vector helpers on tpde::float3 (include/tpde/types.h), the type the shared kernel math
// also uses on the C++ side, so host code and the kernels share one vector type.
#pragma once
#include <cmath>

#include <tpde/types.h>

namespace tpde {
inline float3 operator+(float3 a, float3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline float3 operator-(float3 a, float3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline float3 operator*(float3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
inline float3 operator*(float s, float3 a) { return a * s; }
inline float dot(float3 a, float3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline float3 cross(float3 a, float3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(float3 a) { return std::sqrt(dot(a, a)); }
inline float3 normalize(float3 a) {
  float l = length(a);
  return l > 0.f ? a * (1.f / l) : float3{0.f, 0.f, 0.f};
}
}  // namespace tpde
