// Geometric queries on the loaded scene, and material emission set by name.
#include <tpde/options.h>
#include <tpde/scene.h>

#include <cmath>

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

bool Scene::reflects() const {
  for (const Triangle& t : triangles) {
    const Material& m = materials[t.material];
    const std::array<float, 3> rho = m.reflectance();
    if (m.kd_map >= 0 || rho[0] > 0.f || rho[1] > 0.f || rho[2] > 0.f) return true;
  }
  return false;
}

void Scene::set_emission(const std::string& name, const std::array<float, 3>& ke) {
  if (!(ke[0] >= 0.f && ke[1] >= 0.f && ke[2] >= 0.f) || !std::isfinite(ke[0] + ke[1] + ke[2]))
    throw OptionError("emit", "the radiance of '" + name + "' must be finite and >= 0 in every channel");
  bool found = false;
  for (Material& m : materials)
    if (m.name == name || m.name == name + " (no vt)") m.ke = ke, found = true;
  if (found) return;
  std::string known;
  for (const Material& m : materials)
    if (m.name != "(default)" && m.name.find(" (no vt)") == std::string::npos)
      known += (known.empty() ? "" : ", ") + m.name;
  throw OptionError("emit",
                    "no material '" + name + "' in the scene; its materials: " + (known.empty() ? "(none)" : known));
}

}  // namespace tpde
