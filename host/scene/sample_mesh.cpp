// Builds the sample mesh from the scene: crease-angle normals (or the OBJ's vn), one vertex per
// distinct (position, normal, material) inside each mesh; degenerate faces are dropped.
#include <tpde/sample_mesh.h>

#include <bit>
#include <cmath>
#include <map>
#include <tuple>
#include <unordered_map>

#include "common/vec.h"

namespace tpde {

SampleMesh build_sample_mesh(const Scene& s, float crease_degrees) {
  SampleMesh out;
  const float cos_crease = std::cos(crease_degrees * float(M_PI) / 180.f);
  for (const Mesh& mesh : s.meshes) {
    // Faces around each position of this mesh, in face order (so sums are reproducible).
    std::unordered_map<uint32_t, std::vector<uint32_t>> around;
    std::vector<float3> area_normal(mesh.tri_count);  // cross product: length = 2 * area
    for (uint32_t i = 0; i < mesh.tri_count; ++i) {
      const Triangle& t = s.triangles[mesh.first_tri + i];
      float3 a = s.positions[t.v[0]], b = s.positions[t.v[1]], c = s.positions[t.v[2]];
      area_normal[i] = cross(b - a, c - a);
      if (dot(area_normal[i], area_normal[i]) > 0.f)
        for (int k = 0; k < 3; ++k) around[t.v[k]].push_back(i);
    }
    std::map<std::tuple<uint32_t, uint32_t, uint32_t, uint32_t, uint32_t>, uint32_t> index;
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
            if (dot(fn, normalize(area_normal[g])) >= cos_crease) n = n + area_normal[g];
          n = normalize(n);
        }
        auto key = std::make_tuple(t.v[k], t.material, std::bit_cast<uint32_t>(n.x),
                                   std::bit_cast<uint32_t>(n.y), std::bit_cast<uint32_t>(n.z));
        auto [it, fresh] = index.emplace(key, uint32_t(out.pos.size()));
        if (fresh) {
          out.pos.push_back(s.positions[t.v[k]]);
          out.nrm.push_back(n);
          out.mesh.push_back(t.mesh);
          out.material.push_back(t.material);
        }
        tri[k] = it->second;
      }
      out.tris.push_back(tri);
      out.uv.push_back(uv);
    }
  }
  return out;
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
