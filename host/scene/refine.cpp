// Conforming midpoint splitting (edge_split.h), and --max-edge: every edge longer than the limit
// is split, round after round, until every edge fits.
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>

#include <tpde/sample_mesh.h>
#include "common/vec.h"
#include "scene/edge_split.h"

namespace tpde {

size_t split_edges(SampleMesh& m, const std::function<bool(uint32_t, uint32_t)>& pick,
                   std::vector<std::array<uint32_t, 2>>* parents) {
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
  auto split = [&](uint32_t a, uint32_t b) -> int64_t {
    const auto key = std::minmax(a, b);
    if (!pick(key.first, key.second)) return -1;
    auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    uint32_t v = uint32_t(m.pos.size());
    m.pos.push_back((m.pos[key.first] + m.pos[key.second]) * 0.5f);
    m.nrm.push_back(normalize(m.nrm[a] + m.nrm[b]));
    m.mesh.push_back(m.mesh[a]);
    m.material.push_back(m.material[a]);
    if (parents) parents->push_back({key.first, key.second});
    mid.emplace(key, v);
    return v;
  };
  std::vector<std::array<uint32_t, 3>> next;
  std::vector<std::array<float2, 3>> next_uv;
  next.reserve(m.tris.size() * 2);
  next_uv.reserve(m.tris.size() * 2);
  for (size_t f = 0; f < m.tris.size(); ++f) {
    const auto& t = m.tris[f];
    // Corners of the children by code: 0-2 the parent's corners, 3-5 the midpoints of its edges
    // (0,1), (1,2), (2,0); each child gets its vertices and interpolated texture coordinates.
    const std::array<float2, 3>& puv = m.uv[f];
    int64_t s[3] = {split(t[0], t[1]), split(t[1], t[2]), split(t[2], t[0])};
    auto child = [&](int c0, int c1, int c2) {
      std::array<uint32_t, 3> tri;
      std::array<float2, 3> uv;
      const int codes[3] = {c0, c1, c2};
      for (int k = 0; k < 3; ++k) {
        const int c = codes[k];
        if (c < 3) {
          tri[k] = t[c], uv[k] = puv[c];
        } else {
          const int e = c - 3;
          tri[k] = uint32_t(s[e]);
          uv[k] = float2{0.5f * (puv[e].x + puv[(e + 1) % 3].x), 0.5f * (puv[e].y + puv[(e + 1) % 3].y)};
        }
      }
      next.push_back(tri);
      next_uv.push_back(uv);
    };
    int n = (s[0] >= 0) + (s[1] >= 0) + (s[2] >= 0);
    if (n == 0) {
      child(0, 1, 2);
    } else if (n == 3) {
      child(0, 3, 5);
      child(3, 1, 4);
      child(5, 4, 2);
      child(3, 4, 5);
    } else if (n == 1) {
      int i = s[0] >= 0 ? 0 : s[1] >= 0 ? 1 : 2;  // split edge (t[i], t[i+1])
      child(i, 3 + i, (i + 2) % 3);
      child(3 + i, (i + 1) % 3, (i + 2) % 3);
    } else {
      int i = s[0] < 0 ? 1 : s[1] < 0 ? 2 : 0;  // edges i and i+1 split, edge i+2 not
      const int a = i, b = (i + 1) % 3, c = (i + 2) % 3, m0 = 3 + i, m1 = 3 + (i + 1) % 3;
      child(m0, b, m1);
      float3 d0 = m.pos[t[a]] - m.pos[uint32_t(s[(i + 1) % 3])], d1 = m.pos[uint32_t(s[i])] - m.pos[t[c]];
      if (dot(d0, d0) <= dot(d1, d1)) {
        child(a, m0, m1);
        child(a, m1, c);
      } else {
        child(a, m0, c);
        child(m0, m1, c);
      }
    }
  }
  m.tris.swap(next);
  m.uv.swap(next_uv);
  return mid.size();
}

void refine_max_edge(SampleMesh& m, float max_edge, size_t max_vertices) {
  if (!(max_edge > 0.f)) return;
  const float limit2 = max_edge * max_edge;
  // A triangle whose edges are at most L has an area of at most (sqrt(3) / 4) L^2, so the refined
  // mesh has at least area / that triangles, and at least half as many vertices (Euler): refuse at
  // once what cannot fit, instead of after rounds of work.
  double area = 0;
  for (const auto& t : m.tris) area += 0.5 * double(length(cross(m.pos[t[1]] - m.pos[t[0]], m.pos[t[2]] - m.pos[t[0]])));
  const double least_vertices = 0.5 * area / (0.4330127 * double(max_edge) * double(max_edge));
  auto refuse = [&](double n) {
    char b[160];
    std::snprintf(b, sizeof b, "refining to a max_edge of %g would make %s%.3g sample vertices, more than the memory can hold (%zu)",
                  double(max_edge), n == least_vertices ? "at least " : "more than ", n, max_vertices);
    throw std::runtime_error(b);
  };
  if (least_vertices > double(max_vertices)) refuse(least_vertices);
  for (int round = 0; round < 64; ++round) {
    // Before the round allocates anything: each face's long edges bound the vertices it adds
    // (a shared edge counts twice, so this is an upper bound), and each quadruples at most.
    size_t splits = 0;
    for (const auto& t : m.tris)
      for (int k = 0; k < 3; ++k) {
        const float3 d = m.pos[t[k]] - m.pos[t[(k + 1) % 3]];
        splits += dot(d, d) > limit2;
      }
    if (m.size() + splits > max_vertices) refuse(double(m.size() + splits));
    if (split_edges(m, [&](uint32_t a, uint32_t b) {
          const float3 d = m.pos[a] - m.pos[b];
          return dot(d, d) > limit2;
        }) == 0)
      return;
  }
  throw std::runtime_error("--max-edge: refinement did not converge in 64 rounds");
}

}  // namespace tpde
