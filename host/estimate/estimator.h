// The estimation back ends: the CPU loop and the OpenCL launch both run the shared per-vertex
// function of kernels/estimate_vertex.h over the same tiles and buckets.
#pragma once
#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <tpde/options.h>

#include "estimate/buckets.h"
#include "estimate/side_sums.h"
#include "estimate/tiles.h"
#include "estimate_vertex.h"

namespace tpde {

class Progress;

// The radii and plane tolerances are per vertex (Tiles::vrad).
struct EstimateParams {
  uint32_t flags = 0;            // TP_CONCAVE_FIX | TP_BOUNDARY_FIX | TP_PLUCKER (kernels/estimate_vertex.h)
  Progress* progress = nullptr;  // counts tiles
  uint32_t groups = 0;           // light groups kept apart (the buckets' RayBuckets::group); 0: none
};

// The kernel's scalar parameters for one launch over `t` and `b`.
inline dev::TpEstimateParams device_params(const EstimateParams& p, const Tiles& t, const RayBuckets& b) {
  dev::TpEstimateParams d{};
  d.flags = p.flags;
  d.channels = uint32_t(b.channels);
  d.vertex_count = uint32_t(t.vpos.size());
  d.tile_size = t.tile_size;
  d.groups = p.groups;
  return d;
}

// Per vertex, in tile order.
struct EstimateOutput {
  std::vector<float4> sum;       // RGB power of the crossing segments, times (free area / reachable area)
  std::vector<float4> sum_back;  // the same for crossings from the back (two-sided vertices)
  // Clipped sides: the same sums times the crossing point's (u, v) / r, the fit's first moments.
  std::vector<float4> mom_u, mom_v, mom_u_back, mom_v_back;
  std::vector<float4> sq, sq_back;  // the sums of the squared weights, front and back
  std::vector<uint32_t> hits;       // crossings counted, front
  std::vector<uint32_t> hits_back;
  std::vector<uint32_t> cand;       // segments tested after bucketing
  std::vector<uint32_t> corrected;  // crossings whose origin plane cut the disc (boundary correction)
  // With TP_DIRECTIONS: 6 per vertex, each side's sums times the incident direction (TpOutputs::dir);
  // empty otherwise.
  std::vector<float4> dir;
  // With light groups, their sums and crossings per vertex, group and side (TpOutputs::gsum, ghits);
  // empty otherwise.
  uint32_t groups = 0;
  std::vector<float> gsum;
  std::vector<uint32_t> ghits;
  // Sized for n vertices; `directions`: with the direction sums; `groups`: with those groups' sums.
  void reset(size_t n, bool directions = false, uint32_t groups = 0);
  // The arrays in the kernel's output order (TpOutputs; out_sum .. out_corrected): the eight
  // float4 sums, then the four counters (const where `o` is).
  template <class Self>
  static auto sums(Self& o) {
    return std::array{&o.sum, &o.sum_back, &o.mom_u, &o.mom_v, &o.mom_u_back, &o.mom_v_back, &o.sq, &o.sq_back};
  }
  template <class Self>
  static auto counters(Self& o) {
    return std::array{&o.hits, &o.hits_back, &o.cand, &o.corrected};
  }
  // Adds another launch's output over the same tiles (a chunk of the rays), in float (x, y, z; w is 0).
  EstimateOutput& operator+=(const EstimateOutput& o);
  // Vertex i's side (tile order) as the solve adds it up: the float sums widened to double, the
  // pass's squared sum from them (estimator_cpu.cpp).
  SideSums side(size_t i, bool back) const;
  // Vertex i's direction sums of one side, widened to double (dir must be set).
  DirSums dir_side(size_t i, bool back) const;
  // Vertex i's sums of group g on one side (groups must be set), as a pass's.
  SideSums group_side(size_t i, uint32_t g, bool back, bool grey) const;
};

class Estimator {
 public:
  virtual ~Estimator() = default;
  virtual std::string name() const = 0;
  virtual void estimate(const Tiles& t, const RayBuckets& b, const EstimateParams& p, EstimateOutput& out) = 0;
  virtual size_t device_bytes() const { return 0; }  // peak device memory used so far
  // Vertices per tile for `vertices` sample vertices when the options leave it open. A vertex's
  // sums do not depend on its tile (it reads its own footprint's rows of each entry, in the
  // entries' patch order), so back ends may differ: an OpenCL work-group is a tile, and 64 suits
  // GPUs; on CPU cores (the CPU path, an OpenCL CPU device: cpu_tile_size) larger tiles reuse an
  // entry's rays over more vertices (docs/performance.md, Bucket parameters), as long as every
  // thread has tiles to share.
  virtual uint32_t preferred_tile_size(size_t vertices) const {
    (void)vertices;
    return 64;
  }
};

// The tile size of a back end running on CPU cores (the CPU path; an OpenCL CPU device such as
// PoCL): 256, or fewer down to 64 while `workers` threads or compute units would get under 8
// tiles each.
inline uint32_t cpu_tile_size(size_t vertices, size_t workers) {
  const size_t per = vertices / (8 * std::max<size_t>(1, workers));
  return uint32_t(std::clamp<size_t>(std::bit_floor(std::max<size_t>(per, 1)), 64, 256));
}

std::unique_ptr<Estimator> make_cpu_estimator();
// An OpenCL device (spec.kind Pocl or OpenCL). memory_budget: bytes of device memory the rays may
// use (0: the device's limits decide). source_override replaces the embedded kernel (tests use it
// to check build-error reporting).
std::unique_ptr<Estimator> make_cl_estimator(const DeviceSpec& spec, uint64_t memory_budget = 0,
                                             const std::string& source_override = "");
// Auto resolves to PoCL when it is installed, else the CPU.
std::unique_ptr<Estimator> make_estimator(const DeviceSpec& spec, uint64_t memory_budget = 0);

}  // namespace tpde
