// --memory: how many passes keep one pass's host memory within a budget. The solve's pilot trace
// of the first photons gives the segments per photon; each segment costs its record, its bucketed
// copies and the bucket build's scratch; vertices and tiles cost a fixed amount.
#pragma once
#include <cstddef>
#include <cstdint>

namespace tpde {

struct Options;

struct MemoryPlan {
  int passes = 1;
  uint64_t least_bytes = 0;  // the smallest budget that could run this scene
};

// Throws std::runtime_error when the budget cannot hold even the fixed part and a minimal pass.
MemoryPlan plan_memory(double segments_per_photon, const Options& o, size_t vertices, size_t tile_entries,
                       int channels);

}  // namespace tpde
