// Contact-line splits of the sample mesh (contact_split.h).
#include "scene/contact_split.h"

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/vec.h"
#include "scene/edge_split.h"
#include "trace/embree_ray.h"

namespace tpde {

ContactFinder::ContactFinder(const Scene& scene, float crease_degrees)
    : scene_(scene),
      rtc_(scene),
      fn_(scene.face_normals()),
      cos_crease_(std::cos(crease_degrees * float(M_PI) / 180.f)),
      hair_(1e-5f * std::max(scene.radius, 1e-30f)) {}

RTCRayHit ContactFinder::first_hit(const float3& o, const float3& d, float tnear, float tfar) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh = make_rayhit(o, d, tnear, tfar);
  rtcIntersect1(rtc_.get(), &ctx, &rh);
  return rh;
}

float ContactFinder::crossing_within(const SampleMesh& m, uint32_t a, uint32_t b, float lo, float hi,
                                     float3* face_normal) const {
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
    const float3 o = pa + n * (side * hair_);
    const RTCRayHit rh = first_hit(o, d, lo * len, hi * len);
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

bool ContactFinder::separates(const SampleMesh& m, uint32_t v, const float3& p, const float3& q) const {
  const float3 e = q - p;
  const float len = length(e);
  if (!(len > 0.f)) return false;
  const float3 d = e * (1.f / len), n = m.nrm[v];
  for (const float side : {1.f, -1.f}) {
    const float3 o = p + n * (side * hair_);
    const RTCRayHit rh = first_hit(o, d, 0.f, len);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID || scene_.triangles[rh.hit.primID].mesh == m.mesh[v]) continue;
    const float3 fn = fn_[rh.hit.primID];
    if (std::fabs(dot(fn, n)) <= cos_crease_ && std::fabs(dot(fn, d)) >= 0.05f) return true;
  }
  return false;
}

bool ContactFinder::pierces(const float3& from, const float3& to, uint32_t own, uint32_t* tri, float3* at) const {
  const float3 e = to - from;
  const float len = length(e);
  if (!(len > 0.f)) return false;
  const float3 d = e * (1.f / len);
  float tnear = 0.f;
  for (int step = 0; step < 8; ++step) {  // past the own mesh's faces the segment runs along
    const RTCRayHit rh = first_hit(from, d, tnear, len);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    if (scene_.triangles[rh.hit.primID].mesh != own && std::fabs(dot(fn_[rh.hit.primID], d)) >= 0.05f) {
      *tri = rh.hit.primID;
      *at = from + d * rh.ray.tfar;
      return true;
    }
    tnear = rh.ray.tfar + hair_;
  }
  return false;
}

size_t separate_sides(SampleMesh& m, size_t first, std::vector<std::array<uint32_t, 2>>* parents,
                      const ContactFinder& f) {
  const size_t n_cand = m.size() - first;
  if (n_cand == 0) return 0;
  const size_t base = parents ? parents->size() - n_cand : 0;  // vertex first + k's edge: parents[base + k]
  // The triangles around each candidate (CSR).
  std::vector<uint32_t> start(n_cand + 1, 0), fan;
  for (const auto& t : m.tris)
    for (const uint32_t v : t)
      if (v >= first) ++start[v - first + 1];
  for (size_t k = 0; k < n_cand; ++k) start[k + 1] += start[k];
  fan.resize(start[n_cand]);
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (uint32_t t = 0; t < m.tris.size(); ++t)
      for (const uint32_t v : m.tris[t])
        if (v >= first) fan[fill[v - first]++] = t;
  }
  // Per candidate, the group of each of its triangles: neighbours across an edge through the
  // vertex share a group unless a path between them, near the vertex, crosses a contact.
  std::vector<uint32_t> group(fan.size(), 0);
  std::vector<uint8_t> split(n_cand, 0);
  tbb::parallel_for(size_t(0), n_cand, [&](size_t k) {
    const uint32_t v = uint32_t(first + k), b = start[k], e = start[k + 1];
    if (e - b < 2) return;
    // A hundred hairs from the vertex towards each triangle's centroid: only a contact through
    // the vertex separates them (one a triangle's width away would copy vertices beside it).
    auto near_v = [&](uint32_t t) {
      const auto& tri = m.tris[t];
      const float3 c = (m.pos[tri[0]] + m.pos[tri[1]] + m.pos[tri[2]]) * (1.f / 3.f) - m.pos[v];
      const float len = length(c);
      return len > 0.f ? m.pos[v] + c * (std::min(0.3f * len, f.hair() * 100.f) / len) : m.pos[v];
    };
    for (uint32_t i = b; i < e; ++i) group[i] = i - b;
    auto root = [&](uint32_t i) {
      while (group[b + i] != i) i = group[b + i];
      return i;
    };
    bool separated = false;
    for (uint32_t i = b; i < e; ++i)
      for (uint32_t j = i + 1; j < e; ++j) {
        const auto &ti = m.tris[fan[i]], &tj = m.tris[fan[j]];
        bool adjacent = false;
        for (const uint32_t w : ti)
          if (w != v && (w == tj[0] || w == tj[1] || w == tj[2])) adjacent = true;
        if (!adjacent) continue;
        if (f.separates(m, v, near_v(fan[i]), near_v(fan[j]))) {
          separated = true;
          continue;
        }
        const uint32_t ri = root(i - b), rj = root(j - b);
        if (ri != rj) group[b + std::max(ri, rj)] = std::min(ri, rj);
      }
    if (!separated) return;
    for (uint32_t i = 0; i < e - b; ++i) group[b + i] = root(i);
    split[k] = 1;
  });
  size_t copies = 0;
  for (size_t k = 0; k < n_cand; ++k) {
    if (!split[k]) continue;
    const uint32_t v = uint32_t(first + k), b = start[k], e = start[k + 1];
    std::vector<std::pair<uint32_t, uint32_t>> copy_of;  // (group root, copy)
    for (uint32_t i = b; i < e; ++i) {
      if (group[i] == group[b]) continue;  // the first triangle's group keeps the vertex
      uint32_t copy = 0;
      for (const auto& [g, c] : copy_of)
        if (g == group[i]) copy = c;
      if (copy == 0) {
        copy = uint32_t(m.size());
        m.pos.push_back(m.pos[v]), m.nrm.push_back(m.nrm[v]);
        m.mesh.push_back(m.mesh[v]), m.material.push_back(m.material[v]);
        if (parents) {
          const std::array<uint32_t, 2> ends = (*parents)[base + k];
          parents->push_back(ends);
        }
        copy_of.push_back({group[i], copy});
        ++copies;
      }
      for (uint32_t& c : m.tris[fan[i]])
        if (c == v) c = copy;
    }
  }
  return copies;
}

size_t split_contacts(SampleMesh& m, const ContactFinder& f, float min_edge, int rounds) {
  size_t added = 0;
  size_t fresh = 0;  // vertices from here on are the last round's: only edges that reach one are new
  for (int round = 0; round < rounds; ++round) {
    std::vector<std::array<uint32_t, 2>> parents;
    const size_t first = m.size();
    const size_t n = split_edges(
        m,
        [&](uint32_t a, uint32_t b) {
          const float3 e = m.pos[b] - m.pos[a];
          return std::max(a, b) >= fresh && dot(e, e) > min_edge * min_edge && f.crossing(m, a, b) > 0.f;
        },
        &parents, [&](uint32_t a, uint32_t b) { return f.crossing(m, a, b); });
    if (n == 0) break;
    added += n;
    fresh = first;
  }
  // Then every vertex, the file's own included: a contact can run along the file's edges (a
  // wall gridded with a row at the floor's height), which no split puts a vertex on.
  return added + separate_sides(m, 0, nullptr, f);
}

}  // namespace tpde
