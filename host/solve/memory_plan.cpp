// Pass planning for a memory budget (see memory_plan.h).
#include "solve/memory_plan.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <tpde/options.h>

#include "trace/segment.h"

namespace tpde {
namespace {

constexpr double kPilotMargin = 1.25;           // the pilot is a sample: allow 25% more segments
constexpr uint64_t kBytesPerVertex = 96;        // tile-order position, normal, clip, outputs, sums
constexpr uint64_t kBytesPerEntry = 16;         // one vertex-bucket pair
constexpr uint64_t kFixedBytes = 64ull << 20;   // Embree's scene, code, small tables
constexpr uint64_t kLeastPhotonsPerPass = 1024;

// Host bytes a traced segment costs while its pass is alive: the record, the bucketed copy (three
// float4 and the power channels) and the bucket build's per-ray scratch (patch, two plane
// coordinates, cell, slot).
constexpr double bytes_per_segment(int channels) { return sizeof(Segment) + 3 * 16 + 4 * channels + 5 * 4; }

}  // namespace

MemoryPlan plan_memory(double segments_per_photon, const Options& o, size_t vertices, size_t tile_entries,
                       int channels) {
  const double per_photon = kPilotMargin * segments_per_photon + 0.5;
  const uint64_t fixed = uint64_t(vertices) * kBytesPerVertex + tile_entries * kBytesPerEntry + kFixedBytes;
  const double per_photon_bytes = per_photon * bytes_per_segment(channels);
  MemoryPlan plan;
  plan.least_bytes = fixed + uint64_t(per_photon_bytes * kLeastPhotonsPerPass);
  if (o.memory <= plan.least_bytes)
    throw std::runtime_error("the memory budget of " + std::to_string(o.memory) +
                             " bytes is too small for this scene: it needs " + std::to_string(plan.least_bytes) +
                             " bytes or more");
  const double per_pass = double(o.memory - fixed) / per_photon_bytes;
  plan.passes = std::max(o.passes, int(std::min<double>(double(o.photons), std::ceil(double(o.photons) / per_pass))));
  return plan;
}

}  // namespace tpde
