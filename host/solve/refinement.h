// The adaptive refinement of a solve (--refine auto): after the passes, rounds of splitting the
// sample mesh where the light changes (scene/adaptive_refine.h), each round's new vertices
// estimated from the same photons, so that each gets exactly what a solve on the refined mesh
// would give it.
#pragma once
#include <cstdint>
#include <vector>
#include "estimate/buckets.h"

#include <tpde/options.h>
#include <tpde/scene.h>
#include <tpde/solution.h>

#include "estimate/estimator.h"
#include "estimate/pass_estimator.h"
#include "scene/contact_split.h"
#include "solve/memory_plan.h"
#include "solve/rounds.h"
#include "solve/sides.h"
#include "trace/direct_light.h"
#include "trace/tracer.h"

namespace tpde {

// What the solve hands the refinement: what its pilot and passes found, and the sums and sides
// the new vertices are appended to.
struct SolveState {
  // The pilot's: per scene triangle its hits from behind, which give new vertices their back sides
  // as the solve's within back_radius (back_sides.h), and its segments per photon, for the frames.
  const std::vector<uint64_t>& back_hits;
  float back_radius;
  double segments_per_photon;
  // The passes': their plan and rounds; `segs` holds the segments of pass slot `held` (round *
  // passes + pass; none: passes * rounds or more), which are reused and then overwritten; bucket
  // arrays to reuse (the solve's, their pages faulted in), or none.
  const MemoryPlan& plan;
  uint64_t rounds;
  TracedPass& segs;
  uint64_t held;
  BucketStorage storage;
  // The sums (and with light groups, the tracer's, each group's; else null) and the sides so far,
  // and the power a unit of the sums carries.
  VertexSums& sums;
  std::vector<VertexSums>* groups;
  DiscSides& sides;
  double power;
  // With --direct rays, the shadow rays and the vertices' direct light so far (else null, empty).
  const DirectLight* direct;
  DirectSides& direct_sides;
};

// Refines sol.mesh, appending the new vertices' sums, sides and direct light to the state's. With
// `contacts`, a split edge that crosses a contact line is split there.
void refine_adaptively(const Scene& scene, const Options& o, const Tracer& tracer, Estimator& backend, SolveState& s,
                       const ContactFinder* contacts, Solution& sol, const Logger& log);

// For tests: whether the refinement may keep the passes' segments (it may unless told otherwise);
// without, it traces every pass again for every round, so that the two can be compared bit for
// bit.
void set_refine_keeps_segments(bool keep);

}  // namespace tpde
