// One round of the adaptive refinement (adaptive_refine.h).
#include "scene/adaptive_refine.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "common/vec.h"
#include "scene/edge_split.h"

namespace tpde {

size_t refine_round(SampleMesh& m, const RefineCriterion& c, std::vector<std::array<uint32_t, 2>>* parents) {
  const float min2 = c.min_edge * c.min_edge, coarse2 = c.coarse_edge * c.coarse_edge;
  // The squared length of an edge, in the mean radius of its ends when the criterion has radii.
  auto len2 = [&](uint32_t a, uint32_t b) {
    const float3 d = m.pos[a] - m.pos[b];
    if (c.radius.empty()) return dot(d, d);
    const float r = 0.5f * (c.radius[a] + c.radius[b]);
    return dot(d, d) / (r * r);
  };
  // A triangle with no area (its corners on one line, up to rounding: real files have them, and a
  // split keeps them collinear) shows nothing, and splitting it makes collinear halves whose
  // midpoints fall where vertices already are: on Sibenik such a fan was split again every round,
  // 3-4 vertices at the same places each time, until the round cap. It is never picked; a
  // neighbour's split still splits a shared edge (the mesh stays conforming).
  auto flat = [&](const std::array<uint32_t, 3>& t) {
    const float3 e0 = m.pos[t[1]] - m.pos[t[0]], e1 = m.pos[t[2]] - m.pos[t[0]], e2 = m.pos[t[2]] - m.pos[t[1]];
    const float longest2 = std::max({dot(e0, e0), dot(e1, e1), dot(e2, e2)});
    const float3 n = cross(e0, e1);
    return !(dot(n, n) > 1e-12f * longest2 * longest2);  // height under 1e-6 of the longest edge
  };
  // Score of each triangle: how far past its threshold the worst disagreement (or edge) goes.
  std::vector<std::pair<double, uint32_t>> picked;
  for (uint32_t f = 0; f < m.tris.size(); ++f) {
    const auto& t = m.tris[f];
    if (flat(t)) continue;
    double score = 0;
    bool splittable = false;
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = t[e], b = t[(e + 1) % 3];
      const float l2 = len2(a, b);
      if (!(l2 > min2)) continue;
      splittable = true;
      const double diff = std::fabs(c.value[a] - c.value[b]);
      const double se = c.k * std::sqrt(c.sigma[a] * c.sigma[a] + c.sigma[b] * c.sigma[b]);
      if (diff > se) score = std::max(score, se > 0 ? diff / se : std::numeric_limits<double>::max());
      if (coarse2 > 0 && l2 > coarse2) score = std::max(score, 1.0 + double(l2 / coarse2));
    }
    if (splittable && score > 1) picked.emplace_back(score, f);
  }
  std::stable_sort(picked.begin(), picked.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  // The edges to split, within the budget: a triangle is taken whole or not at all.
  std::set<std::pair<uint32_t, uint32_t>> edges;
  size_t vertices = m.size();
  for (const auto& [score, f] : picked) {
    const auto& t = m.tris[f];
    std::pair<uint32_t, uint32_t> mine[3];
    int n = 0, fresh = 0;
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = t[e], b = t[(e + 1) % 3];
      if (!(len2(a, b) > min2)) continue;
      mine[n] = std::minmax(a, b);
      fresh += !edges.count(mine[n]);
      ++n;
    }
    if (vertices + size_t(fresh) > c.max_vertices) break;
    for (int e = 0; e < n; ++e) edges.insert(mine[e]);
    vertices += size_t(fresh);
  }
  if (edges.empty()) return 0;
  return split_edges(m, [&](uint32_t a, uint32_t b) { return edges.count({a, b}) > 0; }, parents);
}

}  // namespace tpde
