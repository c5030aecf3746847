// Contact corners (contact_corners.h).
#include "scene/contact_corners.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

#include "common/vec.h"
#include "scene/edge_split.h"
#include "trace/embree_scene.h"

namespace tpde {
namespace {

// The barycentric weights of p's projection on triangle abc (may be negative outside).
std::array<float, 3> weights(float3 p, float3 a, float3 b, float3 c) {
  const float3 n = cross(b - a, c - a);
  const float nn = dot(n, n);
  if (!(nn > 0.f)) return {-1.f, -1.f, -1.f};
  const float wa = dot(cross(c - b, p - b), n) / nn, wb = dot(cross(a - c, p - c), n) / nn;
  return {wa, wb, 1.f - wa - wb};
}

struct Corner {
  float3 p;
  uint32_t mesh;  // the mesh of the face it lies on
};

// Every point where a scene edge, cast both ways a little past its ends, meets another mesh's
// face head-on; in triangle order, so the result does not depend on the threads.
std::vector<Corner> find_corners(const Scene& scene, const ContactFinder& f) {
  const float reach = 100.f * f.hair();
  std::vector<std::vector<Corner>> found(scene.triangles.size());
  tbb::parallel_for(size_t(0), scene.triangles.size(), [&](size_t t) {
    const Triangle& tri = scene.triangles[t];
    std::vector<uint32_t> near;
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = tri.v[size_t(k)], b = tri.v[size_t((k + 1) % 3)];
      // Every edge as each triangle has it: a border edge is in one triangle only, and an edge
      // shared the other way round casts the same two rays (the sort below merges their points).
      const float3 pa = scene.positions[a], pb = scene.positions[b];
      const float len = length(pb - pa);
      if (!(len > 0.f)) continue;
      const float3 d = (pb - pa) * (1.f / len);
      const float3 from = pa - d * reach, to = pb + d * reach;
      for (const bool forward : {true, false}) {
        uint32_t hit;
        float3 at;
        if (f.pierces(forward ? from : to, forward ? to : from, tri.mesh, &hit, &at))
          found[t].push_back(Corner{at, scene.triangles[hit].mesh});
      }
      // An end that lies on a face (a box's edge standing on a floor, a partition's at the floor's
      // border, where a ray may slip past the face's edge): the point itself.
      for (const float3& p : {pa, pb}) {
        near.clear();
        f.faces_near(p, reach, near);
        for (const uint32_t g : near) {
          const Triangle& o = scene.triangles[g];
          if (o.mesh == tri.mesh || std::fabs(dot(f.face_normal(g), d)) < 0.05f) continue;
          const std::array<float, 3> w =
              weights(p, scene.positions[o.v[0]], scene.positions[o.v[1]], scene.positions[o.v[2]]);
          if (std::min({w[0], w[1], w[2]}) < -1e-4f) continue;
          found[t].push_back(Corner{p, o.mesh});
        }
      }
    }
  });
  std::vector<Corner> out;
  for (const auto& f_t : found) out.insert(out.end(), f_t.begin(), f_t.end());
  // An end shared by several edges is found by each: once is enough.
  auto key = [](const Corner& c) { return std::make_tuple(c.mesh, c.p.x, c.p.y, c.p.z); };
  std::sort(out.begin(), out.end(), [&](const Corner& a, const Corner& b) { return key(a) < key(b); });
  out.erase(std::unique(out.begin(), out.end(), [&](const Corner& a, const Corner& b) { return key(a) == key(b); }),
            out.end());
  return out;
}

}  // namespace

size_t insert_contact_corners(SampleMesh& m, const Scene& scene, const ContactFinder& f, float min_edge) {
  std::vector<Corner> pending = find_corners(scene, f);
  const float reach = 100.f * f.hair();
  constexpr float kAtVertex = 1e-3f;  // weights this near 1 (or 0) put the point on a vertex (an edge)
  size_t added = 0;
  for (int pass = 0; pass < 8 && !pending.empty(); ++pass) {
    const Scene shape = mesh_as_scene(m);
    const EmbreeScene rtc(shape);
    std::vector<Corner> later;
    std::map<uint32_t, std::array<float, 3>> inside;         // triangle -> the weights of its point
    std::map<std::pair<uint32_t, uint32_t>, float> on_edge;  // (a < b) -> t along a -> b
    std::vector<uint32_t> near;
    for (const Corner& c : pending) {
      bool deferred = false;  // to the next pass, once
      auto defer = [&] {
        if (!deferred) later.push_back(c);
        deferred = true;
      };
      near.clear();
      rtc.faces_near(shape, c.p, reach, near);
      // Every triangle of the face's mesh that holds it: a point on the border of a floor and a
      // wall of one mesh (a partition's top corner) is a corner of both.
      for (const uint32_t t : near) {
        const auto& tri = m.tris[t];
        if (m.mesh[tri[0]] != c.mesh) continue;
        const float longest = std::max({length(m.pos[tri[1]] - m.pos[tri[0]]), length(m.pos[tri[2]] - m.pos[tri[1]]),
                                        length(m.pos[tri[0]] - m.pos[tri[2]])});
        if (longest <= min_edge) continue;
        const std::array<float, 3> w = weights(c.p, m.pos[tri[0]], m.pos[tri[1]], m.pos[tri[2]]);
        if (std::min({w[0], w[1], w[2]}) < -1e-4f || std::max({w[0], w[1], w[2]}) >= 1.f - kAtVertex) continue;
        const int low = int(std::min_element(w.begin(), w.end()) - w.begin());
        if (w[size_t(low)] <= kAtVertex) {
          // On the edge opposite the lowest weight's corner.
          const uint32_t i = tri[size_t((low + 1) % 3)], j = tri[size_t((low + 2) % 3)];
          const float wi = w[size_t((low + 1) % 3)], wj = w[size_t((low + 2) % 3)];
          const float t_ij = wj / (wi + wj);
          const float t_split = i < j ? t_ij : 1.f - t_ij;
          const auto [it, fresh] = on_edge.emplace(std::make_pair(std::min(i, j), std::max(i, j)), t_split);
          if (!fresh && std::fabs(it->second - t_split) > kAtVertex) defer();  // a second point on the edge
        } else if (!inside.emplace(t, w).second) {
          defer();  // a second point in the triangle waits for the next pass
        }
      }
    }
    for (const auto& [t, w] : inside) {
      const std::array<uint32_t, 3> tri = m.tris[t];
      const uint32_t v = uint32_t(m.size());
      const float3 p = m.pos[tri[0]] * w[0] + m.pos[tri[1]] * w[1] + m.pos[tri[2]] * w[2];
      float3 n = m.nrm[tri[0]] * w[0] + m.nrm[tri[1]] * w[1] + m.nrm[tri[2]] * w[2];
      n = length(n) > 0.f ? normalize(n) : m.nrm[tri[0]];
      m.pos.push_back(p), m.nrm.push_back(n), m.mesh.push_back(m.mesh[tri[0]]),
          m.material.push_back(m.material[tri[0]]);
      m.tris[t] = {tri[0], tri[1], v};
      m.tris.push_back({tri[1], tri[2], v});
      m.tris.push_back({tri[2], tri[0], v});
      if (!m.uv.empty()) {
        const std::array<float2, 3> uv = m.uv[t];
        const float2 c{uv[0].x * w[0] + uv[1].x * w[1] + uv[2].x * w[2],
                       uv[0].y * w[0] + uv[1].y * w[1] + uv[2].y * w[2]};
        m.uv[t] = {uv[0], uv[1], c};
        m.uv.push_back({uv[1], uv[2], c});
        m.uv.push_back({uv[2], uv[0], c});
      }
      ++added;
    }
    if (!on_edge.empty())
      added += split_edges(
          m,
          [&](uint32_t a, uint32_t b) {
            return on_edge.count({std::min(a, b), std::max(a, b)}) > 0;
          },
          nullptr,
          [&](uint32_t a, uint32_t b) {
            return on_edge.at({a, b});
          });
    pending.swap(later);
  }
  return added;
}

}  // namespace tpde
