// The estimation back ends: the CPU loop and the OpenCL launch both run the shared per-vertex
// function of kernels/estimate_vertex.h over the same tiles and buckets.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "buckets.h"

namespace tpde {

class Progress;

struct EstimateParams {
  float radius = 0.f;
  float eps = 0.f;         // plane tolerance, see kernels/disc_math.h
  bool plucker = true;     // run the Plücker pre-test before the exact disc test
  uint32_t flags = 0;      // TP_CONCAVE_FIX | TP_BOUNDARY_FIX (kernels/estimate_vertex.h)
  Progress* progress = nullptr;  // counts tiles
};

// Per vertex, in tile order.
struct EstimateOutput {
  std::vector<float4> sum;      // RGB power of the crossing segments, times (free area / reachable area)
  std::vector<uint32_t> hits;   // crossings counted
  std::vector<uint32_t> cand;   // segments tested after bucketing
  std::vector<uint32_t> corrected;  // crossings whose origin plane cut the disc (boundary correction)
};

class Estimator {
 public:
  virtual ~Estimator() = default;
  virtual std::string name() const = 0;
  virtual void estimate(const Tiles& t, const RayBuckets& b, const EstimateParams& p, EstimateOutput& out) = 0;
  virtual size_t device_bytes() const { return 0; }  // peak device memory used so far
};

std::unique_ptr<Estimator> make_cpu_estimator();

// OpenCL devices. spec: "pocl", "opencl" (first device), "opencl:P:D".
struct ClDeviceInfo {
  int platform, device;
  std::string platform_name, device_name;
  unsigned compute_units;
  uint64_t global_mem, max_alloc;
};
std::vector<ClDeviceInfo> list_cl_devices();
bool pocl_available();
// memory_budget: bytes of device memory the rays may use (0: the device's limits decide).
// source_override replaces the embedded kernel (tests use it to check build-error reporting).
std::unique_ptr<Estimator> make_cl_estimator(const std::string& spec, uint64_t memory_budget = 0,
                                             const std::string& source_override = "");

}  // namespace tpde
