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
};
std::vector<ClDeviceInfo> list_cl_devices();
bool pocl_available();

}  // namespace tpde
