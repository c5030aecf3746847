// The plain vector types of tpde's interface. float4 (16 bytes, 16-aligned) has OpenCL's float4
// layout and is the host side of the buffers the kernels read; float3 is three packed floats (12
// bytes, where OpenCL's float3 takes 16), so no buffer shared with the kernels holds float3.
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
