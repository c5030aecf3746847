// Geometric queries on the loaded scene.
#include <tpde/scene.h>

#include "common/vec.h"

namespace tpde {

float3 Scene::face_normal(uint32_t tri) const {
  const Triangle& t = triangles[tri];
  float3 a = positions[t.v[0]], b = positions[t.v[1]], c = positions[t.v[2]];
  return normalize(cross(b - a, c - a));
}

std::vector<float3> Scene::face_normals() const {
  std::vector<float3> n(triangles.size());
  for (uint32_t i = 0; i < n.size(); ++i) n[i] = face_normal(i);
  return n;
}

float Scene::area(uint32_t tri) const {
  const Triangle& t = triangles[tri];
  float3 a = positions[t.v[0]], b = positions[t.v[1]], c = positions[t.v[2]];
  return 0.5f * length(cross(b - a, c - a));
}

size_t Scene::emitter_count() const {
  size_t n = 0;
  for (const Triangle& t : triangles) n += materials[t.material].emits() ? 1 : 0;
  return n;
}

}  // namespace tpde
