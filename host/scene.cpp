// Geometric queries on the loaded scene.
#include "scene.h"

#include "vec.h"

namespace tpde {

float3 Scene::face_normal(uint32_t tri) const {
  const Triangle& t = triangles[tri];
  float3 a = positions[t.v[0]], b = positions[t.v[1]], c = positions[t.v[2]];
  return normalize(cross(b - a, c - a));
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
