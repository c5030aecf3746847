// The OpenCL devices this machine offers (for --list-devices and device choice).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace tpde {

struct ClDeviceInfo {
  int platform, device;
  std::string platform_name, device_name;
  unsigned compute_units;
  uint64_t global_mem, max_alloc;
  bool gpu = false;  // a GPU or accelerator (not a CPU device such as PoCL's)
};
std::vector<ClDeviceInfo> list_cl_devices();
bool pocl_available();
// What --device auto runs on: the first GPU or accelerator OpenCL device, else the CPU path (on a
// CPU, PoCL runs the same kernel a little slower and in more memory: docs/performance.md, Interiors at defaults).
// `why` says which and why, in a phrase.
struct AutoDevice {
  bool opencl = false;
  int platform = 0, device = 0;
  std::string why;
};
AutoDevice choose_auto_device();

}  // namespace tpde
