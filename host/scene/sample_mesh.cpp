// Builds the sample mesh from the scene: crease-angle normals (or the OBJ's vn), one vertex per
// distinct (position, normal, material) inside each mesh; degenerate faces are dropped, and so
// are faces that repeat another's corners (a refinement would multiply them, and mesh viewers
// drop them).
#include <tpde/sample_mesh.h>

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <map>
#include <set>
#include <tuple>
#include <unordered_map>

#include "common/vec.h"

namespace tpde {

// Faces at the crease angle exactly (a model built with 30-degree bevels) are within it: the
// margin is well above the rounding of the normals' cosine, so that the decision does not depend
// on how the coordinates rounded (the same scene scaled by 1000 gives the same normals).
constexpr float kCreaseRounding = 1e-5f;

SampleMesh build_sample_mesh(const Scene& s, float crease_degrees, size_t* duplicates) {
  SampleMesh out;
  if (duplicates) *duplicates = 0;
  const float cos_crease = std::cos(crease_degrees * float(M_PI) / 180.f);
  for (const Mesh& mesh : s.meshes) {
    // Faces around each position of this mesh, in face order (so sums are reproducible).
    std::unordered_map<uint32_t, std::vector<uint32_t>> around;
    std::vector<float3> area_normal(mesh.tri_count);  // cross product: length = 2 * area
    for (uint32_t i = 0; i < mesh.tri_count; ++i) {
      const Triangle& t = s.triangles[mesh.first_tri + i];
      float3 a = s.positions[t.v[0]], b = s.positions[t.v[1]], c = s.positions[t.v[2]];
      area_normal[i] = cross(b - a, c - a);
      // A sliver whose area is within the rounding of its own edges has no direction of its own
      // (its normal is rounding noise, and would turn its neighbours'): degenerate, at any scale.
      // In double: squared lengths of edges near 1e17 overflow float.
      auto len2 = [](float3 u) { return double(u.x) * u.x + double(u.y) * u.y + double(u.z) * u.z; };
      const double noise = 8.0 * FLT_EPSILON * std::max({len2(b - a), len2(c - b), len2(a - c)});
      if (!(len2(area_normal[i]) > noise * noise)) area_normal[i] = float3{0.f, 0.f, 0.f};
      if (dot(area_normal[i], area_normal[i]) > 0.f)
        for (int k = 0; k < 3; ++k) around[t.v[k]].push_back(i);
    }
    std::map<std::tuple<uint32_t, uint32_t, uint32_t, uint32_t, uint32_t>, uint32_t> index;
    std::set<std::array<uint32_t, 3>> corners;  // each kept face's sample vertices, sorted
    for (uint32_t i = 0; i < mesh.tri_count; ++i) {
      const Triangle& t = s.triangles[mesh.first_tri + i];
      const float3 fn = normalize(area_normal[i]);
      if (dot(area_normal[i], area_normal[i]) <= 0.f) continue;  // degenerate: nothing to sample
      std::array<uint32_t, 3> tri;
      std::array<float2, 3> uv{};
      for (int k = 0; k < 3; ++k) {
        if (t.t[k] >= 0 && size_t(t.t[k]) < s.texcoords.size()) uv[k] = s.texcoords[size_t(t.t[k])];
        float3 n{0, 0, 0};
        if (t.n[k] >= 0) n = normalize(s.normals[t.n[k]]);
        if (dot(n, n) == 0.f) {
          for (uint32_t g : around[t.v[k]])
            if (dot(fn, normalize(area_normal[g])) >= cos_crease - kCreaseRounding) n = n + area_normal[g];
          n = normalize(n);
          if (!(dot(n, n) > 0.5f)) n = fn;  // faces that cancel (or overflow): the face's own
        }
        auto key = std::make_tuple(t.v[k], t.material, std::bit_cast<uint32_t>(n.x), std::bit_cast<uint32_t>(n.y),
                                   std::bit_cast<uint32_t>(n.z));
        auto [it, fresh] = index.emplace(key, uint32_t(out.pos.size()));
        if (fresh) {
          out.pos.push_back(s.positions[t.v[k]]);
          out.nrm.push_back(n);
          out.mesh.push_back(t.mesh);
          out.material.push_back(t.material);
        }
        tri[k] = it->second;
      }
      std::array<uint32_t, 3> sorted = tri;
      std::sort(sorted.begin(), sorted.end());
      if (!corners.insert(sorted).second) {
        if (duplicates) ++*duplicates;
        continue;
      }
      out.tris.push_back(tri);
      out.uv.push_back(uv);
    }
  }
  return out;
}

std::vector<double> vertex_areas(const SampleMesh& m) {
  std::vector<double> a(m.size(), 0.0);
  for (const auto& t : m.tris) {
    const double third = double(length(cross(m.pos[t[1]] - m.pos[t[0]], m.pos[t[2]] - m.pos[t[0]]))) / 6.0;
    for (uint32_t v : t) a[v] += third;
  }
  return a;
}

std::vector<float3> SampleMesh::winding_normals() const {
  std::vector<float3> n(pos.size(), float3{0, 0, 0});
  for (const auto& t : tris) {
    const float3 a = cross(pos[t[1]] - pos[t[0]], pos[t[2]] - pos[t[0]]);
    for (uint32_t v : t) n[v] = n[v] + a;
  }
  return n;
}

}  // namespace tpde
