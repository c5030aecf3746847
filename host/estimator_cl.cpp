// The OpenCL path: device selection, the embedded kernel's build (with its log on failure), and
// the launch of one work item per vertex. Rays go to the device once per pass, in chunks when
// they exceed the device's largest allocation or the --memory budget: each chunk sees a copy of
// the cell table clamped to its ray range, so the kernel itself never knows about chunks.
#include <CL/opencl.hpp>

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "embedded_kernels.h"
#include "estimator.h"
#include "progress.h"

namespace tpde {
namespace {

bool is_pocl(const cl::Platform& p) {
  std::string name = p.getInfo<CL_PLATFORM_NAME>(), vendor = p.getInfo<CL_PLATFORM_VENDOR>();
  return name.find("Portable Computing Language") != std::string::npos ||
         vendor.find("pocl") != std::string::npos;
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

std::string describe_devices() {
  std::ostringstream s;
  auto list = list_cl_devices();
  if (list.empty()) return "no OpenCL devices found (is an ICD such as pocl-opencl-icd installed?)";
  s << "available:";
  for (const auto& d : list)
    s << " opencl:" << d.platform << ":" << d.device << " (" << d.platform_name << ": " << d.device_name << ")";
  return s.str();
}

cl::Device select_device(const std::string& spec) {
  auto ps = platforms();
  if (spec == "pocl") {
    for (auto& p : ps)
      if (is_pocl(p)) {
        std::vector<cl::Device> ds;
        p.getDevices(CL_DEVICE_TYPE_ALL, &ds);
        if (!ds.empty()) return ds[0];
      }
    throw std::invalid_argument("--device pocl: no PoCL platform; " + describe_devices());
  }
  int pi = 0, di = 0;
  if (spec != "opencl") {
    char tail = 0;
    if (std::sscanf(spec.c_str(), "opencl:%d:%d%c", &pi, &di, &tail) != 2)
      throw std::invalid_argument("--device: expected cpu, pocl, opencl or opencl:P:D, got '" + spec + "'");
  }
  if (pi < 0 || size_t(pi) >= ps.size())
    throw std::invalid_argument("--device " + spec + ": no such platform; " + describe_devices());
  std::vector<cl::Device> ds;
  try {
    ps[pi].getDevices(CL_DEVICE_TYPE_ALL, &ds);
  } catch (const cl::Error&) {
  }
  if (di < 0 || size_t(di) >= ds.size())
    throw std::invalid_argument("--device " + spec + ": no such device; " + describe_devices());
  return ds[di];
}

class ClEstimator final : public Estimator {
 public:
  ClEstimator(const std::string& spec, uint64_t budget, const std::string& source) : budget_(budget) {
    device_ = select_device(spec);
    context_ = cl::Context(device_);
    queue_ = cl::CommandQueue(context_, device_);
    program_ = cl::Program(context_, source.empty() ? std::string(embedded_kernel("estimate.cl")) : source);
    try {
      program_.build({device_}, "-cl-std=CL1.2 -cl-fp32-correctly-rounded-divide-sqrt");
    } catch (const cl::Error&) {
      std::string log = program_.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device_);
      throw std::runtime_error("OpenCL kernel build failed on " + device_.getInfo<CL_DEVICE_NAME>() +
                               ":\n" + log);
    }
    kernel_ = cl::Kernel(program_, "estimate");
    name_ = "opencl (" + cl::Platform(device_.getInfo<CL_DEVICE_PLATFORM>()).getInfo<CL_PLATFORM_NAME>() +
            ": " + device_.getInfo<CL_DEVICE_NAME>() + ")";
    max_alloc_ = device_.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
    max_group_ = kernel_.getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(device_);
  }

  std::string name() const override { return name_; }
  size_t device_bytes() const override { return peak_bytes_; }

  void estimate(const Tiles& t, const RayBuckets& b, const EstimateParams& p, EstimateOutput& out) override {
    const size_t n = t.vpos.size();
    out.sum.assign(n, float4{0, 0, 0, 0});
    out.hits.assign(n, 0);
    out.cand.assign(n, 0);
    out.corrected.assign(n, 0);
    if (n == 0) return;
    if (t.tile_size > max_group_)
      throw std::invalid_argument("--tile-size " + std::to_string(t.tile_size) + " exceeds the device's work-group limit (" +
                                  std::to_string(max_group_) + ")");
    // Large inputs are used in place (CL_MEM_USE_HOST_PTR: a CPU device such as PoCL reads the
    // host arrays directly instead of copying hundreds of MB into fresh pages first; a GPU copies
    // as before). The host arrays outlive every launch that reads them. Small ones are copied.
    auto ro = [&](const void* data, size_t bytes) {
      const bool in_place = bytes >= 4096;
      return cl::Buffer(context_, CL_MEM_READ_ONLY | (in_place ? CL_MEM_USE_HOST_PTR : CL_MEM_COPY_HOST_PTR),
                        std::max<size_t>(bytes, 16), const_cast<void*>(data));
    };
    cl::Buffer vpos = ro(t.vpos.data(), n * sizeof(float4));
    cl::Buffer vnrm = ro(t.vnrm.data(), n * sizeof(float4));
    cl::Buffer vclip = ro(t.vclip.data(), n * sizeof(uint32_t));
    cl::Buffer sectors = ro(t.sectors.data(), t.sectors.size() * sizeof(float));
    cl::Buffer sector_dir = ro(t.sector_dir.data(), t.sector_dir.size() * sizeof(float4));
    cl::Buffer estart = ro(t.entry_start.data(), t.entry_start.size() * sizeof(uint32_t));
    cl::Buffer entries = ro(t.entries.data(), t.entries.size() * sizeof(uint4));
    cl::Buffer patches = ro(b.patches.data(), b.patches.size() * sizeof(TpPatch));
    cl::Buffer osum(context_, CL_MEM_WRITE_ONLY, n * sizeof(float4));
    cl::Buffer ohits(context_, CL_MEM_WRITE_ONLY, n * sizeof(uint32_t));
    cl::Buffer ocand(context_, CL_MEM_WRITE_ONLY, n * sizeof(uint32_t));
    cl::Buffer ocorr(context_, CL_MEM_WRITE_ONLY, n * sizeof(uint32_t));
    size_t fixed = n * (2 * sizeof(float4) + sizeof(float4) + 4 * sizeof(uint32_t)) +
                   t.sectors.size() * sizeof(float) + t.sector_dir.size() * sizeof(float4) +
                   t.entry_start.size() * 4 + t.entries.size() * sizeof(uint4) +
                   b.patches.size() * sizeof(TpPatch) + b.cell_start.size() * 4;

    // Rays per chunk: each ray array must fit one allocation and all of them the budget.
    const size_t total = b.ray_count(), ray_bytes = 3 * sizeof(float4) + size_t(b.channels) * sizeof(float);
    size_t per_chunk = std::max<size_t>(1, max_alloc_ / sizeof(float4));
    if (budget_ > 0) {
      if (budget_ <= fixed + ray_bytes * 1024)
        throw std::runtime_error("--memory " + std::to_string(budget_) + " is too small for the device data (" +
                                 std::to_string(fixed) + " bytes before any ray)");
      per_chunk = std::min(per_chunk, size_t((budget_ - fixed) / ray_bytes));
    }
    per_chunk = std::min(per_chunk, std::max<size_t>(total, 1));
    chunks_ = 0;
    std::vector<float4> csum(n);
    // One chunk reads the cell table as it is; several each read a copy clamped to their range.
    const bool chunked = per_chunk < total;
    std::vector<uint32_t> chits(n), ccand(n), ccorr(n), cells(chunked ? b.cell_start.size() : 0);
    for (size_t base = 0; base < std::max<size_t>(total, 1); base += per_chunk) {
      const size_t len = std::min(per_chunk, total - std::min(total, base));
      for (size_t i = 0; i < cells.size(); ++i)
        cells[i] = uint32_t(std::min<size_t>(len, b.cell_start[i] - std::min<size_t>(b.cell_start[i], base)));
      cl::Buffer cbuf = chunked ? ro(cells.data(), cells.size() * sizeof(uint32_t))
                                : ro(b.cell_start.data(), b.cell_start.size() * sizeof(uint32_t));
      cl::Buffer rob = ro(b.ray_o.data() + base, len * sizeof(float4));
      cl::Buffer rdb = ro(b.ray_d.data() + base, len * sizeof(float4));
      cl::Buffer rwb = ro(b.ray_w.data() + base * size_t(b.channels), len * size_t(b.channels) * sizeof(float));
      cl::Buffer rnb = ro(b.ray_n.data() + base, len * sizeof(float4));
      peak_bytes_ = std::max(peak_bytes_, fixed + len * ray_bytes);
      int a = 0;
      kernel_.setArg(a++, cl_uint(n));
      kernel_.setArg(a++, cl_uint(t.tile_size));
      for (cl::Buffer* buf : {&vpos, &vnrm, &vclip, &sectors, &sector_dir, &estart, &entries, &patches, &cbuf,
                              &rob, &rdb, &rwb, &rnb})
        kernel_.setArg(a++, *buf);
      kernel_.setArg(a++, cl_uint(b.channels));
      kernel_.setArg(a++, p.radius);
      kernel_.setArg(a++, p.eps);
      kernel_.setArg(a++, cl_int(p.plucker ? 1 : 0));
      kernel_.setArg(a++, cl_uint(p.flags));
      kernel_.setArg(a++, osum);
      kernel_.setArg(a++, ohits);
      kernel_.setArg(a++, ocand);
      kernel_.setArg(a++, ocorr);
      // One work-group per tile (the kernel's barrier needs the group to be exactly the tile).
      queue_.enqueueNDRangeKernel(kernel_, cl::NullRange, cl::NDRange(t.tile_count() * t.tile_size),
                                  cl::NDRange(t.tile_size));
      queue_.enqueueReadBuffer(osum, CL_FALSE, 0, n * sizeof(float4), csum.data());
      queue_.enqueueReadBuffer(ohits, CL_FALSE, 0, n * sizeof(uint32_t), chits.data());
      queue_.enqueueReadBuffer(ocand, CL_FALSE, 0, n * sizeof(uint32_t), ccand.data());
      queue_.enqueueReadBuffer(ocorr, CL_TRUE, 0, n * sizeof(uint32_t), ccorr.data());
      for (size_t v = 0; v < n; ++v) {
        out.sum[v].x += csum[v].x, out.sum[v].y += csum[v].y, out.sum[v].z += csum[v].z;
        out.hits[v] += chits[v];
        out.cand[v] += ccand[v];
        out.corrected[v] += ccorr[v];
      }
      ++chunks_;
      if (p.progress) p.progress->add(std::max<size_t>(1, t.tile_count() * len / std::max<size_t>(total, 1)));
    }
  }

  size_t chunks() const { return chunks_; }

 private:
  cl::Device device_;
  cl::Context context_;
  cl::CommandQueue queue_;
  cl::Program program_;
  cl::Kernel kernel_;
  std::string name_;
  uint64_t budget_ = 0, max_alloc_ = 0;
  size_t max_group_ = 0;
  size_t peak_bytes_ = 0, chunks_ = 0;
};

}  // namespace

std::vector<ClDeviceInfo> list_cl_devices() {
  std::vector<ClDeviceInfo> out;
  auto ps = platforms();
  for (size_t i = 0; i < ps.size(); ++i) {
    std::vector<cl::Device> ds;
    try {
      ps[i].getDevices(CL_DEVICE_TYPE_ALL, &ds);
    } catch (const cl::Error&) {
      continue;
    }
    for (size_t j = 0; j < ds.size(); ++j)
      out.push_back({int(i), int(j), ps[i].getInfo<CL_PLATFORM_NAME>(), ds[j].getInfo<CL_DEVICE_NAME>(),
                     ds[j].getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>(), ds[j].getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>(),
                     ds[j].getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>()});
  }
  return out;
}

bool pocl_available() {
  for (auto& p : platforms())
    if (is_pocl(p)) return true;
  return false;
}

std::unique_ptr<Estimator> make_cl_estimator(const std::string& spec, uint64_t memory_budget,
                                             const std::string& source_override) {
  return std::make_unique<ClEstimator>(spec, memory_budget, source_override);
}

}  // namespace tpde
