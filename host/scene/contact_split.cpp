// Contact-line splits of the sample mesh (contact_split.h).
#include "scene/contact_split.h"

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/vec.h"
#include "scene/edge_split.h"

namespace tpde {

ContactFinder::ContactFinder(const Scene& scene, float crease_degrees)
    : scene_(scene), rtc_(scene), fn_(scene.face_normals()),
      cos_crease_(std::cos(crease_degrees * float(M_PI) / 180.f)), hair_(1e-5f * std::max(scene.radius, 1e-30f)) {}

float ContactFinder::crossing(const SampleMesh& m, uint32_t a, uint32_t b, float3* face_normal) const {
  const float3 pa = m.pos[a], pb = m.pos[b], e = pb - pa;
  const float len = length(e);
  if (!(len > 0.f)) return -1.f;
  const float3 d = e * (1.f / len);
  float3 n = m.nrm[a] + m.nrm[b];
  n = n - d * dot(n, d);  // across the edge, in the surface's normal plane
  if (!(length(n) > 0.f)) return -1.f;
  n = normalize(n);
  float best = -1.f;
  for (const float side : {1.f, -1.f}) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh{};
    const float3 o = pa + n * (side * hair_);
    rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z;
    rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
    rh.ray.tnear = 0.05f * len, rh.ray.tfar = 0.95f * len;
    rh.ray.mask = 0xFFFFFFFFu, rh.ray.flags = 0, rh.ray.time = 0.f;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(rtc_.get(), &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
    if (scene_.triangles[rh.hit.primID].mesh == m.mesh[a]) continue;
    const float3 fn = fn_[rh.hit.primID];
    // A face across the surface (not a coplanar neighbour or a gentle curve), met head-on (a ray
    // grazing along a face that holds the edge is no crossing).
    if (std::fabs(dot(fn, n)) > cos_crease_ || std::fabs(dot(fn, d)) < 0.05f) continue;
    const float t = rh.ray.tfar / len;
    if (best < 0.f || t < best) {
      best = t;
      if (face_normal) *face_normal = fn;
    }
  }
  return best;
}

size_t separate_sides(SampleMesh& m, size_t first, std::vector<std::array<uint32_t, 2>>& parents,
                      const ContactFinder& f) {
  const size_t n_new = m.size() - first;
  if (n_new == 0) return 0;
  const size_t base = parents.size() - n_new;  // vertex first + k's edge: parents[base + k]
  // The contact face at each new vertex (from its edge), and the triangles around new vertices.
  std::vector<float3> face(n_new, float3{0, 0, 0});
  std::vector<uint8_t> on_contact(n_new, 0);
  tbb::parallel_for(size_t(0), n_new, [&](size_t k) {
    const auto [a, b] = parents[base + k];
    float3 fn;
    const float t = f.crossing(m, a, b, &fn);
    if (t < 0.f) return;
    // Only where the split went to the crossing (not a midpoint that happens to lie near one).
    const float3 p = m.pos[a] + (m.pos[b] - m.pos[a]) * t;
    const float3 d = p - m.pos[first + k];
    if (dot(d, d) > 1e-8f * dot(m.pos[b] - m.pos[a], m.pos[b] - m.pos[a])) return;
    on_contact[k] = 1, face[k] = fn;
  });
  std::vector<std::vector<uint32_t>> around(n_new);
  for (uint32_t t = 0; t < m.tris.size(); ++t)
    for (const uint32_t v : m.tris[t])
      if (v >= first && on_contact[v - first]) around[v - first].push_back(t);
  size_t copies = 0;
  for (size_t k = 0; k < n_new; ++k) {
    if (!on_contact[k]) continue;
    const uint32_t v = uint32_t(first + k);
    std::vector<uint32_t> behind;
    bool front = false;
    for (const uint32_t t : around[k]) {
      const auto& tri = m.tris[t];
      const float3 c = (m.pos[tri[0]] + m.pos[tri[1]] + m.pos[tri[2]]) * (1.f / 3.f);
      if (dot(c - m.pos[v], face[k]) < 0.f) behind.push_back(t);
      else front = true;
    }
    if (!front || behind.empty()) continue;
    const uint32_t copy = uint32_t(m.size());
    m.pos.push_back(m.pos[v]), m.nrm.push_back(m.nrm[v]);
    m.mesh.push_back(m.mesh[v]), m.material.push_back(m.material[v]);
    const std::array<uint32_t, 2> ends = parents[base + k];
    parents.push_back(ends);
    for (const uint32_t t : behind)
      for (uint32_t& c : m.tris[t])
        if (c == v) c = copy;
    ++copies;
  }
  return copies;
}

size_t split_contacts_once(SampleMesh& m, const ContactFinder& f, float min_edge,
                           std::vector<std::array<uint32_t, 2>>& parents,
                           const std::function<bool(uint32_t, uint32_t)>& also) {
  const size_t first = m.size();
  const size_t n = split_edges(
      m,
      [&](uint32_t a, uint32_t b) {
        const float3 e = m.pos[b] - m.pos[a];
        return dot(e, e) > min_edge * min_edge && (!also || also(a, b)) && f.crossing(m, a, b) > 0.f;
      },
      &parents, [&](uint32_t a, uint32_t b) { return f.crossing(m, a, b); });
  return n == 0 ? 0 : n + separate_sides(m, first, parents, f);
}

size_t split_contacts(SampleMesh& m, const ContactFinder& f, float min_edge, int rounds) {
  size_t added = 0;
  for (int round = 0; round < rounds; ++round) {
    std::vector<std::array<uint32_t, 2>> parents;
    const size_t n = split_contacts_once(m, f, min_edge, parents);
    if (n == 0) break;
    added += n;
  }
  return added;
}

}  // namespace tpde
