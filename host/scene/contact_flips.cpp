// Delaunay edge flips where the contact splits worked (contact_flips.h).
#include "scene/contact_flips.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <unordered_map>
#include <vector>

#include "common/vec.h"

namespace tpde {
namespace {

uint64_t edge_key(uint32_t a, uint32_t b) { return uint64_t(std::min(a, b)) << 32 | std::max(a, b); }

// The angle at o between o->p and o->q, in radians.
double angle_at(const float3& o, const float3& p, const float3& q) {
  const float3 u = p - o, v = q - o;
  return std::atan2(double(length(cross(u, v))), double(dot(u, v)));
}

}  // namespace

size_t flip_contact_triangles(SampleMesh& m, size_t first, const ContactFinder& f) {
  const size_t nt = m.tris.size();
  // Each edge's triangles (two on a manifold edge; -1 where none). An edge of more than two is
  // marked {-1, -1}: never flipped, and no flip may make it again.
  std::unordered_map<uint64_t, std::array<int64_t, 2>> faces;
  faces.reserve(3 * nt);
  std::vector<uint64_t> shared;
  for (size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      auto [it, fresh] = faces.try_emplace(edge_key(m.tris[t][size_t(k)], m.tris[t][size_t((k + 1) % 3)]),
                                           std::array<int64_t, 2>{int64_t(t), -1});
      if (fresh) continue;
      if (it->second[1] < 0)
        it->second[1] = int64_t(t);
      else
        shared.push_back(it->first);
    }
  for (const uint64_t e : shared) faces[e] = {-1, -1};
  std::deque<uint64_t> queue;
  for (size_t t = 0; t < nt; ++t)
    if (std::max({m.tris[t][0], m.tris[t][1], m.tris[t][2]}) >= first)
      for (int k = 0; k < 3; ++k) queue.push_back(edge_key(m.tris[t][size_t(k)], m.tris[t][size_t((k + 1) % 3)]));
  const bool uv = !m.uv.empty();
  size_t flips = 0;
  const size_t cap = 20 * nt + 1000;  // Lawson's flips end; this guards against rounding cycles
  while (!queue.empty() && flips < cap) {
    const uint64_t key = queue.front();
    queue.pop_front();
    const auto it = faces.find(key);
    if (it == faces.end() || it->second[1] < 0) continue;
    const size_t t1 = size_t(it->second[0]), t2 = size_t(it->second[1]);
    // t1 = (a, b, c) with the edge a -> b, t2 = (b, a, d).
    int k1 = 0;
    while (k1 < 3 && edge_key(m.tris[t1][size_t(k1)], m.tris[t1][size_t((k1 + 1) % 3)]) != key) ++k1;
    const uint32_t a = m.tris[t1][size_t(k1)], b = m.tris[t1][size_t((k1 + 1) % 3)],
                   c = m.tris[t1][size_t((k1 + 2) % 3)];
    int k2 = 0;
    while (k2 < 3 && !(m.tris[t2][size_t(k2)] == b && m.tris[t2][size_t((k2 + 1) % 3)] == a)) ++k2;
    if (k2 == 3) continue;  // the two disagree on the edge's direction: not one oriented surface
    const uint32_t d = m.tris[t2][size_t((k2 + 2) % 3)];
    if (c == d || faces.count(edge_key(c, d))) continue;
    if (m.mesh[c] != m.mesh[a] || m.mesh[d] != m.mesh[a] || m.material[c] != m.material[a] ||
        m.material[d] != m.material[a] || m.material[b] != m.material[a])
      continue;
    const float3 pa = m.pos[a], pb = m.pos[b], pc = m.pos[c], pd = m.pos[d];
    // Delaunay's rule: the angles opposite the edge sum to more than 180 degrees, by a margin
    // (0.06 degrees) that float rounding of the corners cannot cross, so that a scene and a copy
    // of it rounded differently (scaled by 10^3) flip alike; near-cocircular quads are fine as
    // they are.
    if (angle_at(pc, pa, pb) + angle_at(pd, pb, pa) <= M_PI + 1e-3) continue;
    // One plane: the quad's corners within a millionth of its size of the plane of its area.
    const float3 area = cross(pb - pa, pc - pa) + cross(pa - pb, pd - pb);
    if (!(length(area) > 0.f)) continue;
    const float3 n = normalize(area);
    const float size = std::max({length(pb - pa), length(pc - pa), length(pd - pa)});
    if (std::fabs(dot(pc - pa, n)) > 1e-6f * size || std::fabs(dot(pd - pa, n)) > 1e-6f * size) continue;
    // Convex: both new triangles (c, a, d) and (d, b, c) turn the quad's way.
    if (!(dot(cross(pa - pc, pd - pc), n) > 0.f) || !(dot(cross(pb - pd, pc - pd), n) > 0.f)) continue;
    std::array<float2, 3> uv1{}, uv2{};
    if (uv) {
      uv1 = m.uv[t1], uv2 = m.uv[t2];
      const float2 ua1 = uv1[size_t(k1)], ub1 = uv1[size_t((k1 + 1) % 3)];
      const float2 ub2 = uv2[size_t(k2)], ua2 = uv2[size_t((k2 + 1) % 3)];
      if (ua1.x != ua2.x || ua1.y != ua2.y || ub1.x != ub2.x || ub1.y != ub2.y) continue;  // a seam
    }
    if (f.crosses(m, c, d)) continue;  // the new edge would cross a contact
    m.tris[t1] = {c, a, d};
    m.tris[t2] = {d, b, c};
    if (uv) {
      const float2 ua = uv1[size_t(k1)], ub = uv1[size_t((k1 + 1) % 3)], uc = uv1[size_t((k1 + 2) % 3)];
      const float2 ud = uv2[size_t((k2 + 2) % 3)];
      m.uv[t1] = {uc, ua, ud};
      m.uv[t2] = {ud, ub, uc};
    }
    faces.erase(it);
    faces[edge_key(c, d)] = {int64_t(t1), int64_t(t2)};
    for (auto [edge, from, to] :
         {std::array<uint64_t, 3>{edge_key(a, d), t2, t1}, std::array<uint64_t, 3>{edge_key(b, c), t1, t2}}) {
      const auto e = faces.find(edge);
      if (e == faces.end()) continue;
      for (int64_t& s : e->second)
        if (s == int64_t(from)) s = int64_t(to);
    }
    for (const uint64_t e : {edge_key(a, c), edge_key(a, d), edge_key(b, c), edge_key(b, d)}) queue.push_back(e);
    ++flips;
  }
  return flips;
}

}  // namespace tpde
