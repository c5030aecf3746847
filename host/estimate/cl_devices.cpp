// Listing OpenCL devices and selecting one.
#include "estimate/cl_devices.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace tpde {
namespace {

bool is_pocl(const cl::Platform& p) {
  std::string name = p.getInfo<CL_PLATFORM_NAME>(), vendor = p.getInfo<CL_PLATFORM_VENDOR>();
  return name.find("Portable Computing Language") != std::string::npos || vendor.find("pocl") != std::string::npos;
}

std::vector<cl::Platform> platforms() {
  std::vector<cl::Platform> ps;
  try {
    cl::Platform::get(&ps);
  } catch (const cl::Error&) {
    ps.clear();  // no ICD installed: CL_PLATFORM_NOT_FOUND_KHR
  }
  return ps;
}

std::vector<cl::Device> devices_of(const cl::Platform& p) {
  std::vector<cl::Device> ds;
  try {
    p.getDevices(CL_DEVICE_TYPE_ALL, &ds);
  } catch (const cl::Error&) {
    ds.clear();
  }
  return ds;
}

std::string describe_devices() {
  std::ostringstream s;
  auto list = list_cl_devices();
  if (list.empty()) return "no OpenCL devices found (is an ICD such as pocl-opencl-icd installed?)";
  s << "available:";
  for (const auto& d : list)
    s << " opencl:" << d.platform << ":" << d.device << " (" << d.platform_name << ": " << d.device_name << ")";
  return s.str();
}

}  // namespace

std::vector<ClDeviceInfo> list_cl_devices() {
  std::vector<ClDeviceInfo> out;
  auto ps = platforms();
  for (size_t i = 0; i < ps.size(); ++i) {
    auto ds = devices_of(ps[i]);
    for (size_t j = 0; j < ds.size(); ++j)
      out.push_back({int(i), int(j), ps[i].getInfo<CL_PLATFORM_NAME>(), ds[j].getInfo<CL_DEVICE_NAME>(),
                     ds[j].getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>(), ds[j].getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>(),
                     ds[j].getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>(),
                     (ds[j].getInfo<CL_DEVICE_TYPE>() & (CL_DEVICE_TYPE_GPU | CL_DEVICE_TYPE_ACCELERATOR)) != 0});
  }
  return out;
}

namespace {

// Whether the ICD loader's vendor list (/etc/OpenCL/vendors, unless OCL_ICD_VENDORS names
// another) holds only PoCL, a CPU device: then auto needs no OpenCL at all, whose start maps
// about 60 MB of libraries.
bool only_pocl_installed() {
  if (std::getenv("OCL_ICD_VENDORS")) return false;
  std::error_code ec;
  bool any = false;
  for (const auto& e : std::filesystem::directory_iterator("/etc/OpenCL/vendors", ec)) {
    if (e.path().extension() != ".icd") continue;
    std::ifstream f(e.path());
    std::string lib;
    std::getline(f, lib);
    if (lib.find("pocl") == std::string::npos) return false;
    any = true;
  }
  return any && !ec;
}

AutoDevice find_auto_device() {
  AutoDevice a;
  if (only_pocl_installed()) {
    a.why = "auto: the only OpenCL device here is PoCL on the CPU, where the CPU path runs the same kernel faster";
    return a;
  }
  const std::vector<ClDeviceInfo> list = list_cl_devices();
  for (const ClDeviceInfo& d : list)
    if (d.gpu) {
      a.opencl = true, a.platform = d.platform, a.device = d.device;
      a.why = "auto: the first GPU or accelerator";
      return a;
    }
  a.why = list.empty() ? "auto: no OpenCL device"
                       : "auto: the OpenCL devices here are CPUs, where the CPU path runs the same kernel faster";
  return a;
}

}  // namespace

// The devices do not change during a run: the choice is made once (the solve asks three times).
AutoDevice choose_auto_device() {
  static const AutoDevice chosen = find_auto_device();
  return chosen;
}

bool pocl_available() {
  for (auto& p : platforms())
    if (is_pocl(p) && !devices_of(p).empty()) return true;
  return false;
}

cl::Device select_cl_device(const DeviceSpec& spec) {
  auto ps = platforms();
  if (spec.kind == DeviceSpec::Kind::Pocl) {
    for (auto& p : ps)
      if (is_pocl(p)) {
        auto ds = devices_of(p);
        if (!ds.empty()) return ds[0];
      }
    throw OptionError("device", "no PoCL platform; " + describe_devices());
  }
  if (spec.kind != DeviceSpec::Kind::OpenCL) throw OptionError("device", spec.str() + " is not an OpenCL device");
  const int pi = std::max(spec.platform, 0), di = std::max(spec.device, 0);
  if (size_t(pi) >= ps.size()) throw OptionError("device", spec.str() + ": no such platform; " + describe_devices());
  auto ds = devices_of(ps[pi]);
  if (size_t(di) >= ds.size()) throw OptionError("device", spec.str() + ": no such device; " + describe_devices());
  return ds[di];
}

}  // namespace tpde
