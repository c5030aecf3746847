// --memory: how many passes keep the whole run's peak resident memory within a budget, or why no
// number can. What is resident when the plan is made (the scene, the Embree scene, the sample
// mesh, the disc clips, the tiles, the OpenCL runtime) is measured; everything allocated after it
// is counted from the sizes of its arrays: per pass the segments (with the tracer's blocks in
// flight), the bucketed copies and the cell table, the bucket build's scratch and the pass's tile
// entries (the copies per segment come from the solve's pilot trace of the first photons, bucketed
// into the estimator's frames as the passes will be); per vertex the sums and results; after the
// solve the solution and the outputs (the PLY's arrays, or the image and the renderer's Embree
// scene). Without a budget the run is planned for 1 GiB where the scene and its outputs fit in it,
// else for the machine's memory, so that a run it cannot hold is refused, not killed; a pass no
// larger than the pilot is then run as it is, unplanned. The refinement after the passes keeps
// their segments only in what room the budget has left then (refine_room), measured as it goes.
#pragma once
#include <cstddef>
#include <cstdint>

#include "trace/segment.h"

namespace tpde {

struct Options;
class DiscEstimator;

struct MemoryPlan {
  uint64_t passes = 1;
  uint64_t budget = 0;             // --memory; without it 1 GiB, or the machine's memory when the scene needs more
  uint64_t least_bytes = 0;        // the smallest budget that could run this scene
  uint64_t segments_per_pass = 0;  // an upper estimate, for the caller to reserve
  // The pilot's copies per segment in the estimator's frames, binned and stored (0: not measured,
  // the run unplanned): the refinement's rounds are sized with them (refine_round_bytes).
  double binned_per_segment = 0, stored_per_segment = 0;
  uint64_t tracer_bytes = 0;  // the tracer's blocks in flight while a pass is traced
};

struct PlanInputs {
  size_t vertices = 0, triangles = 0;   // of the sample mesh
  const DiscEstimator* disc = nullptr;  // tpde: its frames bucket the passes; nullptr: the photon map
  const Segments* pilot = nullptr;      // the pilot's segments, photons [0, pilot_photons)
  uint64_t pilot_photons = 0;
  bool opencl = false;
  size_t groups = 0;  // light groups (--groups), each with its own sums
};

// Before the estimator is set up (its frames are sized for a pass's segments): the fewest passes
// whose segment records alone fit the budget (or the machine), at `segments_per_photon` from the
// pilot. Throws, as plan_memory does, when no --memory was given and fitting those records would
// take more passes than are ever chosen automatically.
uint64_t least_passes(const Options& o, double segments_per_photon);
// The passes the frames are sized for (the rays per pass that choose the patch count, the cell
// budget and the cells' aspect, frames.h): least_passes without this process's resident memory,
// so that every rank, and every run of the same options and pilot, sizes the same frames.
uint64_t frame_passes(const Options& o, double segments_per_photon);

// Throws std::runtime_error, saying what does not fit, when the budget (or the machine) cannot
// hold the run with any number of passes (or, without --memory, with as many as are chosen
// automatically).
MemoryPlan plan_memory(const Options& o, const PlanInputs& in);

// The refinement (--refine auto) after the passes keeps the passes' segments for its rounds where
// they fit (solve/refinement.cpp): the bytes of the plan's budget not resident now (less the
// slack), and what one of its rounds needs beside what is resident: bucketing a pass of
// `segments` (the records themselves already held) for `vertices` new vertices of the
// `plan_vertices` the passes estimated, and those vertices' arrays while the round runs.
uint64_t refine_room(const Options& o, const MemoryPlan& plan);
uint64_t refine_round_bytes(const Options& o, const MemoryPlan& plan, uint64_t segments, size_t vertices,
                            size_t plan_vertices);

// The memory the sample vertices must fit in: --memory, else 1 GiB (as the passes are planned)
// unless what is resident already fills it (a scene as loaded is never refused for its size), then
// the machine's.
uint64_t sample_memory_budget(const Options& o);

// Throws std::runtime_error, before any work, where --memory cannot hold `pyramid_bytes` (the
// textures' float mip pyramids, built for the vertices' reflectance after the passes) beside
// what is resident now.
void check_texture_room(const Options& o, uint64_t pyramid_bytes);
// The most sample vertices --max-edge and --refine auto may make within that: checked before the
// mesh is refined and before each refinement round, at the worst bytes a vertex can hold over the
// run (sample_vertex_bytes).
size_t max_sample_vertices(const Options& o);
uint64_t sample_vertex_bytes(const Options& o);
// The vertices a refinement round may still add within sample_memory_budget, beside what is
// resident now, at kRefinedVertexBytes each (memory_plan.cpp).
// With `groups` light groups, the room their solutions will take for the `vertices` so far is kept.
size_t refined_vertex_room(const Options& o, size_t groups = 0, size_t vertices = 0);

}  // namespace tpde
