// OpenCL platforms and devices: listing them, and finding the one a DeviceSpec names.
#pragma once
#include <CL/opencl.hpp>

#include <tpde/devices.h>
#include <tpde/options.h>

namespace tpde {

// The device spec.kind (Pocl or OpenCL) names; OptionError("device", ...) listing what is
// available when there is no such device.
cl::Device select_cl_device(const DeviceSpec& spec);

}  // namespace tpde
