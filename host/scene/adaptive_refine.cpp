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
  // Score of each triangle: how far past its threshold the worst disagreement (or edge) goes.
  std::vector<std::pair<double, uint32_t>> picked;
  for (uint32_t f = 0; f < m.tris.size(); ++f) {
    const auto& t = m.tris[f];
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
