// The split criterion of --refine auto: one round picks the triangles of the sample mesh where
// the estimate says the light changes more than the mesh can show, and splits them conformingly
// (edge_split.h). A triangle is picked when two of its vertices disagree by more than k times
// their combined standard error, |E_i - E_j| > k sqrt(s_i^2 + s_j^2), or when one of its edges is
// longer than `coarse_edge` (a shadow or a patch of light can lie wholly inside a large triangle,
// whose vertices then agree); edges no longer than `min_edge` are never split, since discs closer
// than their radius see nearly the same crossings. A flat triangle, or a sliver no taller than a
// tenth of min_edge, is not picked for disagreement (its halves are slivers with their new vertices
// beside old ones; adaptive_refine.cpp). Picked triangles are split on every edge longer
// than min_edge, the most disagreeing first (ties by index) while the vertex budget lasts; the
// round is deterministic.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include <tpde/sample_mesh.h>

namespace tpde {

struct RefineCriterion {
  std::vector<double> value;  // per vertex: the estimate compared (luminance of E, lit side)
  std::vector<double> sigma;  // per vertex: its standard error
  double k = 3;               // disagreement threshold in combined standard errors
  double relative = 0;        // ... and, on edges no longer than relative_edge, this fraction of the two values' mean
  float relative_edge = 0.f;
  float min_edge = 0.f;     // never split an edge this short or shorter
  float coarse_edge = 0.f;  // always split an edge longer (0: no such rule)
  // Per vertex, when set: its disc radius, and min_edge and coarse_edge are in units of the mean
  // radius of an edge's ends.
  std::vector<float> radius;
  size_t max_vertices = 0;  // budget for the whole mesh
  // Triangles whose corners all precede this vertex were scored by an earlier round, with the same
  // values, and not picked: they are not scored again (0: score all).
  uint32_t scored_below = 0;
};

// Splits the picked triangles; returns the number of vertices added (numbered from the old size),
// with `parents`, each one's edge ends; `cut_by_budget` says whether the budget left picked
// triangles whole.
// With `where` (contact_split.h), a split edge that crosses a contact is split there instead of at
// its midpoint (where(a, b) in (0, 1) for a < b, or anything outside it for the midpoint).
size_t refine_round(SampleMesh& m, const RefineCriterion& c, std::vector<std::array<uint32_t, 2>>* parents = nullptr,
                    const std::function<float(uint32_t, uint32_t)>& where = nullptr, bool* cut_by_budget = nullptr);

}  // namespace tpde
