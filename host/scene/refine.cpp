// Conforming midpoint splitting (edge_split.h), in parallel with the same result as in face order,
// and --max-edge: every edge longer than the limit is split, round after round, until every edge fits.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <tpde/sample_mesh.h>
#include "common/vec.h"
#include "scene/edge_split.h"

namespace tpde {

size_t split_edges(SampleMesh& m, const std::function<bool(uint32_t, uint32_t)>& pick,
                   std::vector<std::array<uint32_t, 2>>* parents,
                   const std::function<float(uint32_t, uint32_t)>& where) {
  // In four steps, each parallel where it costs (a serial map of midpoints is slower on the rounds
  // of --max-edge over a large mesh): the predicate on every face edge (slot
  // 3 f + e, edge (t[e], t[e + 1])); the picked slots sorted by edge, then slot, so that an edge's
  // first slot in face order numbers its midpoint, as the faces meet their edges; the midpoints'
  // attributes from their first slots; the children, at offsets from their counts per face.
  const size_t F = m.tris.size(), base = m.pos.size();
  // Slots and children are numbered in 32 bits: up to 4 children per face.
  if (F >= UINT32_MAX / 4) throw std::length_error("split_edges: too many faces (" + std::to_string(F) + ")");
  // Slot i's edge, its ends in the face's order.
  auto ends = [&](size_t i) { return std::pair{m.tris[i / 3][i % 3], m.tris[i / 3][(i % 3 + 1) % 3]}; };
  std::vector<uint8_t> picked(3 * F);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, 3 * F, 3 * 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      const auto [a, b] = ends(i);
      picked[i] = pick(std::min(a, b), std::max(a, b));
    }
  });
  struct Slot {
    uint64_t edge;  // min end << 32 | max end
    uint32_t slot;
    bool operator<(const Slot& o) const { return edge != o.edge ? edge < o.edge : slot < o.slot; }
  };
  std::vector<Slot> slots;
  for (size_t i = 0; i < 3 * F; ++i)
    if (picked[i]) {
      const auto [a, b] = ends(i);
      slots.push_back({uint64_t(std::min(a, b)) << 32 | std::max(a, b), uint32_t(i)});
    }
  if (slots.empty()) return 0;  // the faces as they are
  tbb::parallel_sort(slots.begin(), slots.end());
  // first[i]: whether slot i is its edge's first; then, by a prefix sum in slot order, the new
  // vertex of every picked slot.
  std::vector<uint32_t> mid(3 * F, UINT32_MAX);
  for (size_t k = 0; k < slots.size(); ++k)
    if (k == 0 || slots[k].edge != slots[k - 1].edge) mid[slots[k].slot] = 0;
  std::vector<uint32_t> first_slot;  // per new vertex
  for (size_t i = 0; i < 3 * F; ++i)
    if (mid[i] == 0) mid[i] = uint32_t(base + first_slot.size()), first_slot.push_back(uint32_t(i));
  for (size_t k = 1; k < slots.size(); ++k)
    if (slots[k].edge == slots[k - 1].edge) mid[slots[k].slot] = mid[slots[k - 1].slot];
  const size_t added = first_slot.size();
  m.pos.resize(base + added);
  m.nrm.resize(base + added);
  m.mesh.resize(base + added);
  m.material.resize(base + added);
  if (parents) parents->resize(parents->size() + added);
  std::array<uint32_t, 2>* par = parents ? parents->data() + parents->size() - added : nullptr;
  std::vector<float> at(where ? added : 0);  // per new vertex: its place from the edge's lower end
  tbb::parallel_for(size_t(0), added, [&](size_t k) {
    const auto [a, b] = ends(first_slot[k]);
    const size_t v = base + k;
    const uint32_t lo = std::min(a, b), hi = std::max(a, b);
    if (where) {
      const float t = at[k] = where(lo, hi);
      m.pos[v] = m.pos[lo] + (m.pos[hi] - m.pos[lo]) * t;
      m.nrm[v] = normalize(m.nrm[lo] * (1.f - t) + m.nrm[hi] * t);
    } else {
      m.pos[v] = (m.pos[lo] + m.pos[hi]) * 0.5f;
      m.nrm[v] = normalize(m.nrm[a] + m.nrm[b]);
    }
    m.mesh[v] = m.mesh[a];
    m.material[v] = m.material[a];
    if (par) par[k] = {std::min(a, b), std::max(a, b)};
  });
  // Children per face: 1, 2, 3 or 4 for 0 to 3 split edges.
  std::vector<uint32_t> offset(F + 1, 0);
  for (size_t f = 0; f < F; ++f)
    offset[f + 1] = offset[f] + 1 + uint32_t(picked[3 * f]) + picked[3 * f + 1] + picked[3 * f + 2];
  std::vector<std::array<uint32_t, 3>> next(offset[F]);
  std::vector<std::array<float2, 3>> next_uv(offset[F]);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, F, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t f = r.begin(); f < r.end(); ++f) {
      const auto& t = m.tris[f];
      // Corners of the children by code: 0-2 the parent's corners, 3-5 the midpoints of its edges
      // (0,1), (1,2), (2,0); each child gets its vertices and interpolated texture coordinates.
      const std::array<float2, 3>& puv = m.uv[f];
      const int64_t s[3] = {picked[3 * f] ? int64_t(mid[3 * f]) : -1, picked[3 * f + 1] ? int64_t(mid[3 * f + 1]) : -1,
                            picked[3 * f + 2] ? int64_t(mid[3 * f + 2]) : -1};
      size_t out = offset[f];
      auto child = [&](int c0, int c1, int c2) {
        std::array<uint32_t, 3>& tri = next[out];
        std::array<float2, 3>& uv = next_uv[out];
        ++out;
        const int codes[3] = {c0, c1, c2};
        for (int k = 0; k < 3; ++k) {
          const int c = codes[k];
          if (c < 3) {
            tri[k] = t[c], uv[k] = puv[c];
          } else {
            const int e = c - 3;
            tri[k] = uint32_t(s[e]);
            // The new vertex's place along the face's edge (t[e], t[e + 1]): `at` runs from the
            // edge's lower end.
            float w = 0.5f;
            if (!at.empty()) {
              const float t_lo = at[size_t(s[e]) - base];
              w = t[e] < t[(e + 1) % 3] ? t_lo : 1.f - t_lo;
            }
            uv[k] =
                float2{puv[e].x * (1.f - w) + puv[(e + 1) % 3].x * w, puv[e].y * (1.f - w) + puv[(e + 1) % 3].y * w};
          }
        }
      };
      const int n = (s[0] >= 0) + (s[1] >= 0) + (s[2] >= 0);
      if (n == 0) {
        child(0, 1, 2);
      } else if (n == 3) {
        child(0, 3, 5);
        child(3, 1, 4);
        child(5, 4, 2);
        child(3, 4, 5);
      } else if (n == 1) {
        const int i = s[0] >= 0 ? 0 : s[1] >= 0 ? 1 : 2;  // split edge (t[i], t[i+1])
        child(i, 3 + i, (i + 2) % 3);
        child(3 + i, (i + 1) % 3, (i + 2) % 3);
      } else {
        const int i = s[0] < 0 ? 1 : s[1] < 0 ? 2 : 0;  // edges i and i+1 split, edge i+2 not
        const int a = i, b = (i + 1) % 3, c = (i + 2) % 3, m0 = 3 + i, m1 = 3 + (i + 1) % 3;
        child(m0, b, m1);
        const float3 d0 = m.pos[t[a]] - m.pos[uint32_t(s[(i + 1) % 3])], d1 = m.pos[uint32_t(s[i])] - m.pos[t[c]];
        if (dot(d0, d0) <= dot(d1, d1)) {
          child(a, m0, m1);
          child(a, m1, c);
        } else {
          child(a, m0, c);
          child(m0, m1, c);
        }
      }
    }
  });
  m.tris.swap(next);
  m.uv.swap(next_uv);
  return added;
}

void refine_max_edge(SampleMesh& m, float max_edge, size_t max_vertices) {
  if (!(max_edge > 0.f)) return;
  const float limit2 = max_edge * max_edge;
  // A triangle whose edges are at most L has an area of at most (sqrt(3) / 4) L^2, so the refined
  // mesh has at least area / that triangles, and at least half as many vertices (Euler): refuse at
  // once what cannot fit, instead of after rounds of work.
  double area = 0;
  for (const auto& t : m.tris)
    area += 0.5 * double(length(cross(m.pos[t[1]] - m.pos[t[0]], m.pos[t[2]] - m.pos[t[0]])));
  const double least_vertices = 0.5 * area / (0.4330127 * double(max_edge) * double(max_edge));
  auto refuse = [&](double n) {
    char b[160];
    std::snprintf(b, sizeof b,
                  "refining to a max_edge of %g would make %s%.3g sample vertices, more than the memory can hold (%zu)",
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
