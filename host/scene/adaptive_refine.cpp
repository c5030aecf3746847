// One round of the adaptive refinement (adaptive_refine.h).
#include "scene/adaptive_refine.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <unordered_set>

#include "common/vec.h"
#include "scene/edge_split.h"

namespace tpde {

size_t refine_round(SampleMesh& m, const RefineCriterion& c, std::vector<std::array<uint32_t, 2>>* parents,
                    const std::function<float(uint32_t, uint32_t)>& where, bool* cut_by_budget) {
  if (cut_by_budget) *cut_by_budget = false;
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
  // midpoints fall where vertices already are, so such a fan would be split again every refinement
  // round, a few vertices at the same places each time, until the round cap. It is never picked; a
  // neighbour's split still splits a shared edge (the mesh stays conforming).
  // Flat: a height over the longest edge under 1e-6 of its length, or under the rounding of the
  // corners' coordinates (8 ulps of the largest; a collinear midpoint away from the origin is off
  // its line by that much).
  // The same case with a little area, a sliver: no taller than a tenth of min_edge (in its
  // corners' mean radius). Its halves are slivers again, with new vertices beside old ones (within
  // its height), so a fan of slivers would add a few vertices, each a small fraction of r from an
  // old one, round after round. It is not picked for its vertices' disagreement either (a coarse
  // edge still splits it).
  enum class Shape { Flat, Sliver, Fine };
  auto shape = [&](const std::array<uint32_t, 3>& t) {
    const float3 a = m.pos[t[0]], b = m.pos[t[1]], p = m.pos[t[2]];
    const float3 e0 = b - a, e1 = p - a, e2 = p - b;
    const float longest2 = std::max({dot(e0, e0), dot(e1, e1), dot(e2, e2)});
    float big = 0.f;
    for (const float3& q : {a, b, p}) big = std::max({big, std::fabs(q.x), std::fabs(q.y), std::fabs(q.z)});
    const float htol = std::max(1e-6f * std::sqrt(longest2), 8.f * FLT_EPSILON * big);
    const float3 n = cross(e0, e1);  // |n| = longest edge x the height over it
    const float n2 = dot(n, n);
    if (!(n2 > longest2 * htol * htol)) return Shape::Flat;
    const float r = c.radius.empty() ? 1.f : (c.radius[t[0]] + c.radius[t[1]] + c.radius[t[2]]) / 3.f;
    return n2 > longest2 * 0.01f * min2 * r * r ? Shape::Fine : Shape::Sliver;
  };
  // Score of each triangle: how far past its threshold the worst disagreement (or edge) goes.
  std::vector<std::pair<double, uint32_t>> picked;
  for (uint32_t f = 0; f < m.tris.size(); ++f) {
    const auto& t = m.tris[f];
    if (t[0] < c.scored_below && t[1] < c.scored_below && t[2] < c.scored_below) continue;
    const Shape form = shape(t);
    if (form == Shape::Flat) continue;
    const bool thin = form == Shape::Sliver;
    double score = 0;
    bool splittable = false;
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = t[e], b = t[(e + 1) % 3];
      const float l2 = len2(a, b);
      if (!(l2 > min2)) continue;
      splittable = true;
      const double diff = std::fabs(c.value[a] - c.value[b]);
      double se = c.k * std::sqrt(c.sigma[a] * c.sigma[a] + c.sigma[b] * c.sigma[b]);
      if (l2 <= c.relative_edge * c.relative_edge)
        se = std::max(se, c.relative * 0.5 * (std::fabs(c.value[a]) + std::fabs(c.value[b])));
      if (diff > se && !thin) score = std::max(score, se > 0 ? diff / se : std::numeric_limits<double>::max());
      if (coarse2 > 0 && l2 > coarse2) score = std::max(score, 1.0 + double(l2 / coarse2));
    }
    if (splittable && score > 1) picked.emplace_back(score, f);
  }
  std::stable_sort(picked.begin(), picked.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  // The edges to split, within the budget: a triangle is taken whole or not at all.
  std::unordered_set<uint64_t> taken;
  std::vector<uint64_t> edges;  // min end << 32 | max end
  size_t vertices = m.size();
  for (const auto& [score, f] : picked) {
    const auto& t = m.tris[f];
    uint64_t mine[3];
    int n = 0, fresh = 0;
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = t[e], b = t[(e + 1) % 3];
      if (!(len2(a, b) > min2)) continue;
      mine[n] = uint64_t(std::min(a, b)) << 32 | std::max(a, b);
      fresh += !taken.count(mine[n]);
      ++n;
    }
    if (vertices + size_t(fresh) > c.max_vertices) {
      if (cut_by_budget) *cut_by_budget = true;
      break;
    }
    for (int e = 0; e < n; ++e)
      if (taken.insert(mine[e]).second) edges.push_back(mine[e]);
    vertices += size_t(fresh);
  }
  if (edges.empty()) return 0;
  std::sort(edges.begin(), edges.end());
  const auto at = [&](uint32_t a, uint32_t b) {
    const float t = where(a, b);
    return t > 0.f && t < 1.f ? t : 0.5f;
  };
  return split_edges(
      m, [&](uint32_t a, uint32_t b) { return std::binary_search(edges.begin(), edges.end(), uint64_t(a) << 32 | b); },
      parents, where ? std::function<float(uint32_t, uint32_t)>(at) : nullptr);
}

}  // namespace tpde
