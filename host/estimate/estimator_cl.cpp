// The OpenCL path: the embedded kernel's build (with its log on failure) and two interface
// checks before the first launch (the kernel's arguments by name, and the struct layouts the
// device sees), then one work item per vertex. Rays go to the device once per pass, in chunks when
// they exceed the device's largest allocation or the --memory budget: each chunk sees a copy of
// the cell table clamped to its ray range, so the kernel itself never knows about chunks.
#include <CL/opencl.hpp>

#include <algorithm>
#include <array>
#include <cstring>
#include <stdexcept>

#include "common/progress.h"
#include "estimate/cl_devices.h"
#include "estimate/embedded_kernels.h"
#include "estimate/estimator.h"

namespace tpde {
using namespace dev;
namespace {

// The estimate kernel's arguments, in order, as kernels/estimate.cl names them.
enum Arg {
  kParams,
  kVpos,
  kVnrm,
  kVside,
  kVrad,
  kSectors,
  kSectorDir,
  kTileEntryStart,
  kEntries,
  kPatches,
  kCellStart,
  kRayOx,
  kRayOy,
  kRayOz,
  kRayDx,
  kRayDy,
  kRayDz,
  kRayT1,
  kRayT2,
  kRayMesh,
  kRayOrigin,
  kTriN,
  kRayW,
  kRayGroup,
  kOutSum,
  kOutSumBack,
  kOutMomU,
  kOutMomV,
  kOutMomUBack,
  kOutMomVBack,
  kOutSq,
  kOutSqBack,
  kOutHits,
  kOutHitsBack,
  kOutCand,
  kOutCorrected,
  kOutDir,
  kOutGsum,
  kOutGhits,
  kArgCount
};
constexpr std::array<const char*, kArgCount> kArgNames = {
    "params",         "vpos",           "vnrm",       "vside",
    "vrad",           "sectors",        "sector_dir", "tile_entry_start",
    "entries",        "patches",        "cell_start", "ray_ox",
    "ray_oy",         "ray_oz",         "ray_dx",     "ray_dy",
    "ray_dz",         "ray_t1",         "ray_t2",     "ray_mesh",
    "ray_origin",     "tri_n",          "ray_w",      "ray_group",
    "out_sum",        "out_sum_back",   "out_mom_u",  "out_mom_v",
    "out_mom_u_back", "out_mom_v_back", "out_sq",     "out_sq_back",
    "out_hits",       "out_hits_back",  "out_cand",   "out_corrected",
    "out_dir",        "out_gsum",       "out_ghits"};

static_assert(sizeof(TpEstimateParams) == 32 && alignof(TpEstimateParams) == 4, "TpEstimateParams is ABI");
static_assert(sizeof(TpPatch) == 96 && alignof(TpPatch) == 16, "TpPatch is ABI");
static_assert(sizeof(float4) == 16 && sizeof(uint4) == 16 && sizeof(int4) == 16, "vector types are ABI");

class ClEstimator final : public Estimator {
 public:
  ClEstimator(const DeviceSpec& spec, uint64_t budget, const std::string& source) : budget_(budget) {
    device_ = select_cl_device(spec);
    context_ = cl::Context(device_);
    queue_ = cl::CommandQueue(context_, device_);
    build(source.empty() ? std::string(embedded_kernel("estimate.cl")) : source);
    kernel_ = cl::Kernel(program_, "estimate");
    check_arguments();
    check_layouts();
    name_ = "opencl (" + cl::Platform(device_.getInfo<CL_DEVICE_PLATFORM>()).getInfo<CL_PLATFORM_NAME>() + ": " +
            device_.getInfo<CL_DEVICE_NAME>() + ")";
    max_alloc_ = device_.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
    max_group_ = kernel_.getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(device_);
    if (device_.getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_CPU)
      cpu_units_ = device_.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
  }

  std::string name() const override { return name_; }
  // A work-group is a tile: 64 suits GPUs; a CPU device (PoCL) takes the CPU path's larger tiles,
  // whose entries' rays serve more vertices from cache (docs/performance.md, Bucket parameters);
  // either within the kernel's limit on this device.
  uint32_t preferred_tile_size(size_t vertices) const override {
    const size_t want = cpu_units_ ? cpu_tile_size(vertices, cpu_units_) : 64;
    return uint32_t(std::min<size_t>(want, std::max<size_t>(1, max_group_)));
  }
  size_t device_bytes() const override { return peak_bytes_; }

  void estimate(const Tiles& t, const RayBuckets& b, const EstimateParams& p, EstimateOutput& out) override {
    const size_t n = t.vpos.size();
    const bool directions = (p.flags & TP_DIRECTIONS) != 0;
    out.reset(n, directions, p.groups);
    if (n == 0) return;
    if (t.tile_size > max_group_)
      throw OptionError("tile_size", "tiles of " + std::to_string(t.tile_size) +
                                         " vertices exceed the device's work-group limit (" +
                                         std::to_string(max_group_) + ")");
    set_vertex_inputs(t, b, directions, p.groups);
    const size_t total = b.ray_count(), per_chunk = rays_per_chunk(t, b, directions, p.groups);
    const bool chunked = per_chunk < total;
    kernel_.setArg(kParams, device_params(p, t, b));
    EstimateOutput co;
    co.reset(n, directions, p.groups);
    std::vector<uint32_t> cells(chunked ? b.cell_start.size() : 0);
    for (size_t base = 0; base < std::max<size_t>(total, 1); base += per_chunk) {
      const size_t len = std::min(per_chunk, total - std::min(total, base));
      // One chunk reads the cell table as it is; several each read a copy clamped to their range.
      for (size_t i = 0; i < cells.size(); ++i)
        cells[i] = uint32_t(std::min<size_t>(len, b.cell_start[i] - std::min<size_t>(b.cell_start[i], base)));
      launch_chunk(t, b, base, len, chunked ? cells.data() : b.cell_start.data(), co);
      out += co;
      if (p.progress) p.progress->add(std::max<size_t>(1, t.tile_count() * len / std::max<size_t>(total, 1)));
    }
    inputs_.clear();  // the in-place buffers must not outlive the host arrays they point into
  }

 private:
  void build(const std::string& source) {
    program_ = cl::Program(context_, source);
    try {
      program_.build({device_}, "-cl-std=CL1.2 -cl-fp32-correctly-rounded-divide-sqrt -cl-kernel-arg-info");
    } catch (const cl::Error&) {
      std::string log = program_.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device_);
      throw std::runtime_error("OpenCL kernel build failed on " + device_.getInfo<CL_DEVICE_NAME>() + ":\n" + log);
    }
  }

  // The host sets arguments by position: the kernel must name them in the same order.
  void check_arguments() {
    const cl_uint count = kernel_.getInfo<CL_KERNEL_NUM_ARGS>();
    if (count != kArgCount)
      throw std::runtime_error("OpenCL kernel 'estimate' takes " + std::to_string(count) +
                               " arguments, the host passes " + std::to_string(kArgCount));
    for (cl_uint a = 0; a < count; ++a) {
      std::string name = kernel_.getArgInfo<CL_KERNEL_ARG_NAME>(a);
      name.erase(std::find(name.begin(), name.end(), '\0'), name.end());
      if (name != kArgNames[a])
        throw std::runtime_error("OpenCL kernel 'estimate': argument " + std::to_string(a) + " is '" + name +
                                 "', the host passes '" + kArgNames[a] + "'");
    }
  }

  // The structs that cross to the device must have the same layout there (tp_abi_layout).
  void check_layouts() {
    uint32_t host[TP_ABI_WORDS], device[TP_ABI_WORDS] = {};
    tp_abi_layout(host);
    cl::Kernel probe(program_, "tp_abi_probe");
    cl::Buffer buf(context_, CL_MEM_WRITE_ONLY, sizeof device);
    probe.setArg(0, buf);
    queue_.enqueueNDRangeKernel(probe, cl::NullRange, cl::NDRange(1), cl::NullRange);
    queue_.enqueueReadBuffer(buf, CL_TRUE, 0, sizeof device, device);
    for (int k = 0; k < TP_ABI_WORDS; ++k)
      if (host[k] != device[k])
        throw std::runtime_error("OpenCL device " + device_.getInfo<CL_DEVICE_NAME>() +
                                 " lays out the kernel's structs "
                                 "differently from the host (word " +
                                 std::to_string(k) + ": " + std::to_string(device[k]) + " against " +
                                 std::to_string(host[k]) + ")");
  }

  // Bytes per vertex of an output argument (out_sum .. out_corrected, in EstimateOutput's order).
  static size_t output_size(Arg a) { return a < kOutHits ? sizeof(float4) : sizeof(uint32_t); }

  // A read-only buffer over `bytes` of host data. Large inputs are used in place
  // (CL_MEM_USE_HOST_PTR: a CPU device such as PoCL reads the host arrays directly instead of
  // copying hundreds of MB into fresh pages; a GPU still copies them); the host arrays outlive
  // every launch that reads them. Small ones (and empty ones) get a buffer of their own of at
  // least 16 bytes, into which exactly `bytes` are copied: nothing past the host array is read.
  cl::Buffer input(const void* data, size_t bytes) {
    if (bytes >= 4096)
      return cl::Buffer(context_, CL_MEM_READ_ONLY | CL_MEM_USE_HOST_PTR, bytes, const_cast<void*>(data));
    cl::Buffer buf(context_, CL_MEM_READ_ONLY, std::max<size_t>(bytes, 16));
    if (bytes > 0) queue_.enqueueWriteBuffer(buf, CL_TRUE, 0, bytes, data);
    return buf;
  }

  void set_input(Arg a, const void* data, size_t bytes) {
    inputs_.push_back(input(data, bytes));
    kernel_.setArg(a, inputs_.back());
  }

  void set_vertex_inputs(const Tiles& t, const RayBuckets& b, bool directions, uint32_t groups) {
    const size_t n = t.vpos.size();
    inputs_.clear();
    set_input(kVpos, t.vpos.data(), n * sizeof(float4));
    set_input(kVnrm, t.vnrm.data(), n * sizeof(float4));
    set_input(kVside, t.vside.data(), n * sizeof(uint4));
    set_input(kVrad, t.vrad.data(), n * sizeof(float));
    set_input(kSectors, t.sectors.data(), t.sectors.size() * sizeof(float));
    set_input(kSectorDir, t.sector_dir.data(), t.sector_dir.size() * sizeof(float4));
    set_input(kTileEntryStart, t.entry_start.data(), t.entry_start.size() * sizeof(uint32_t));
    set_input(kEntries, t.entries.data(), t.entries.size() * sizeof(uint4));
    set_input(kPatches, b.patches.data(), b.patches.size() * sizeof(TpPatch));
    set_input(kTriN, b.tri_n.data(), b.tri_n.size() * sizeof(float4));
    for (int a = kOutSum; a <= kOutCorrected; ++a) {
      outputs_[a - kOutSum] = cl::Buffer(context_, CL_MEM_WRITE_ONLY, n * output_size(Arg(a)));
      kernel_.setArg(a, outputs_[a - kOutSum]);
    }
    // The direction sums' buffer is a placeholder the kernel never writes without TP_DIRECTIONS.
    dir_out_ = cl::Buffer(context_, CL_MEM_WRITE_ONLY, directions ? 6 * n * sizeof(float4) : sizeof(float4));
    kernel_.setArg(kOutDir, dir_out_);
    // The light groups' sums and crossings (placeholders without groups), one allocation each.
    if (n * groups * 2 * TP_GROUP_FLOATS * 4 > max_alloc_)
      throw std::runtime_error("the light groups' sums (" + std::to_string(n * groups * 2 * TP_GROUP_FLOATS * 4) +
                               " bytes) exceed the device's largest allocation (" + std::to_string(max_alloc_) +
                               "): use fewer groups or the CPU path");
    gsum_out_ = cl::Buffer(context_, CL_MEM_READ_WRITE, std::max<size_t>(16, n * groups * 2 * TP_GROUP_FLOATS * 4));
    ghits_out_ = cl::Buffer(context_, CL_MEM_READ_WRITE, std::max<size_t>(16, n * groups * 2 * 4));
    kernel_.setArg(kOutGsum, gsum_out_);
    kernel_.setArg(kOutGhits, ghits_out_);
  }

  // Bytes that do not depend on the rays, and the rays per chunk: each ray array must fit one
  // allocation and all of them the budget.
  size_t rays_per_chunk(const Tiles& t, const RayBuckets& b, bool directions, uint32_t groups) {
    const size_t n = t.vpos.size();
    fixed_bytes_ = n * (2 * sizeof(float4) + sizeof(uint4) + (directions ? 14 : 8) * sizeof(float4) +
                        4 * sizeof(uint32_t) + size_t(groups) * 2 * (TP_GROUP_FLOATS + 1) * 4) +
                   t.sectors.size() * sizeof(float) + t.sector_dir.size() * sizeof(float4) + t.entry_start.size() * 4 +
                   t.entries.size() * sizeof(uint4) + b.patches.size() * sizeof(TpPatch) + b.cell_start.size() * 4 +
                   b.tri_n.size() * sizeof(float4);
    ray_bytes_ = 8 * sizeof(float) + (groups ? 3 : 2) * sizeof(uint32_t) + size_t(b.channels) * sizeof(float);
    // The largest per-ray array is the power (channels floats), and each chunk carries TP_LANES
    // rays of padding.
    size_t per_chunk = std::max<size_t>(1, max_alloc_ / (size_t(b.channels) * sizeof(float)) - TP_LANES);
    if (budget_ > 0) {
      if (budget_ <= fixed_bytes_ + ray_bytes_ * 1024)
        throw std::runtime_error("the memory budget of " + std::to_string(budget_) +
                                 " bytes is too small for the device data (" + std::to_string(fixed_bytes_) +
                                 " bytes before any ray)");
      per_chunk = std::min(per_chunk, size_t((budget_ - fixed_bytes_) / ray_bytes_) - TP_LANES);
    }
    return std::min(per_chunk, std::max<size_t>(b.ray_count(), 1));
  }

  void launch_chunk(const Tiles& t, const RayBuckets& b, size_t base, size_t len, const uint32_t* cells,
                    EstimateOutput& co) {
    const size_t n = t.vpos.size(), C = size_t(b.channels);
    const size_t keep = inputs_.size();
    set_input(kCellStart, cells, b.cell_start.size() * sizeof(uint32_t));
    // Each chunk's arrays run TP_LANES past its last ray (the next chunk's rays, or the padding).
    const size_t padded = len + TP_LANES;
    const Arg float_args[] = {kRayOx, kRayOy, kRayOz, kRayDx, kRayDy, kRayDz, kRayT1, kRayT2};
    const float* float_arrays[] = {b.ox.data(), b.oy.data(), b.oz.data(), b.dx.data(),
                                   b.dy.data(), b.dz.data(), b.t1.data(), b.t2.data()};
    for (int k = 0; k < 8; ++k) set_input(float_args[k], float_arrays[k] + base, padded * sizeof(float));
    set_input(kRayMesh, b.mesh.data() + base, padded * sizeof(uint32_t));
    set_input(kRayOrigin, b.origin.data() + base, padded * sizeof(uint32_t));
    set_input(kRayW, b.w.data() + base * C, padded * C * sizeof(float));
    if (b.group.empty())
      set_input(kRayGroup, nullptr, 0);
    else
      set_input(kRayGroup, b.group.data() + base, padded * sizeof(uint32_t));
    peak_bytes_ = std::max(peak_bytes_, fixed_bytes_ + padded * ray_bytes_);
    // One work-group per tile (the kernel's barrier needs the group to be exactly the tile).
    queue_.enqueueNDRangeKernel(kernel_, cl::NullRange, cl::NDRange(t.tile_count() * t.tile_size),
                                cl::NDRange(t.tile_size));
    // EstimateOutput's arrays are in the arguments' order (out_sum .. out_corrected).
    const auto sums = EstimateOutput::sums(co);
    const auto counts = EstimateOutput::counters(co);
    static_assert(sums.size() == kOutHits - kOutSum && counts.size() == kOutCorrected - kOutHits + 1);
    void* host[kOutCorrected - kOutSum + 1];
    for (size_t k = 0; k < sums.size(); ++k) host[k] = sums[k]->data();
    for (size_t k = 0; k < counts.size(); ++k) host[sums.size() + k] = counts[k]->data();
    if (!co.dir.empty()) queue_.enqueueReadBuffer(dir_out_, CL_FALSE, 0, co.dir.size() * sizeof(float4), co.dir.data());
    if (!co.gsum.empty()) {
      queue_.enqueueReadBuffer(gsum_out_, CL_FALSE, 0, co.gsum.size() * sizeof(float), co.gsum.data());
      queue_.enqueueReadBuffer(ghits_out_, CL_FALSE, 0, co.ghits.size() * sizeof(uint32_t), co.ghits.data());
    }
    for (int a = kOutSum; a <= kOutCorrected; ++a)
      queue_.enqueueReadBuffer(outputs_[a - kOutSum], a == kOutCorrected ? CL_TRUE : CL_FALSE, 0,
                               n * output_size(Arg(a)), host[a - kOutSum]);
    inputs_.resize(keep);  // this chunk's ray buffers
  }

  cl::Device device_;
  cl::Context context_;
  cl::CommandQueue queue_;
  cl::Program program_;
  cl::Kernel kernel_;
  std::vector<cl::Buffer> inputs_;
  cl::Buffer outputs_[kOutCorrected - kOutSum + 1];
  cl::Buffer dir_out_, gsum_out_, ghits_out_;
  std::string name_;
  uint64_t budget_ = 0, max_alloc_ = 0;
  size_t max_group_ = 0, fixed_bytes_ = 0, ray_bytes_ = 0, peak_bytes_ = 0;
  size_t cpu_units_ = 0;  // compute units of a CPU device; 0 on any other
};

}  // namespace

std::unique_ptr<Estimator> make_cl_estimator(const DeviceSpec& spec, uint64_t memory_budget,
                                             const std::string& source_override) {
  return std::make_unique<ClEstimator>(spec, memory_budget, source_override);
}

}  // namespace tpde
