// The plain vector types of tpde's interface. They are also the host side of the OpenCL ABI: the
// device code (kernels/) sees the same layouts as OpenCL's float3 / float4 (16-byte float4).
#pragma once

namespace tpde {

struct float2 {
  float x, y;
};
struct float3 {
  float x, y, z;
};
struct alignas(16) float4 {
  float x, y, z, w;
};

}  // namespace tpde
