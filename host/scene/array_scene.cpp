// A scene from arrays a caller already holds (the Python module's tpde.Scene): checked as the
// loaders check files, then recentred on the bounding box of the vertices its faces use.
#include <tpde/load.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace tpde {
namespace {

constexpr double kMaxCoordinate = 1e17;  // as for OBJ scenes (obj_loader.cpp)

std::string what_at(const char* array, size_t i) { return std::string(array) + "[" + std::to_string(i) + "]"; }

}  // namespace

LoadResult make_scene(const std::string& name, const ArrayScene& a) {
  auto fail = [&](const std::string& what) { throw InputError(name, 0, what); };
  if (a.positions.size() % 3) fail("positions must hold 3 numbers per vertex");
  if (a.triangles.size() % 3) fail("triangles must hold 3 indices per triangle");
  const size_t nv = a.positions.size() / 3, nt = a.triangles.size() / 3;
  if (nt == 0) fail("no triangles");
  if (a.materials.empty()) fail("no materials");
  if (!a.material_of.empty() && a.material_of.size() != nt) fail("one material index per triangle is needed");
  if (!a.mesh_of.empty() && a.mesh_of.size() != nt) fail("one mesh index per triangle is needed");
  if (!a.normals.empty() && a.normals.size() != a.positions.size()) fail("normals must hold 3 numbers per vertex");
  for (size_t i = 0; i < a.triangles.size(); ++i)
    if (a.triangles[i] >= nv)
      fail(what_at("triangles", i / 3) + " names vertex " + std::to_string(a.triangles[i]) + " of " +
           std::to_string(nv));
  for (size_t t = 0; t < a.material_of.size(); ++t)
    if (a.material_of[t] >= a.materials.size())
      fail(what_at("materials of triangle", t) + " is " + std::to_string(a.material_of[t]) + ", past the " +
           std::to_string(a.materials.size()) + " materials");
  for (size_t m = 0; m < a.materials.size(); ++m)
    for (int c = 0; c < 3; ++c) {
      const float kd = a.materials[m].kd[size_t(c)], ke = a.materials[m].ke[size_t(c)];
      if (!(kd >= 0.f && kd <= 1.f))
        fail("kd of material " + std::to_string(m) + " must lie in [0, 1] (a reflectance)");
      if (!(ke == 0.f || (ke >= 1.2e-38f && ke <= 1e38f)))
        fail("ke of material " + std::to_string(m) + " must be 0 or between 1.2e-38 and 1e38 (radiance, W/(m^2 sr))");
    }
  for (size_t i = 0; i < a.positions.size(); ++i)
    if (!std::isfinite(a.positions[i])) fail(what_at("positions", i / 3) + " is not finite");

  LoadResult res;
  Scene& s = res.scene;
  s.path = name;
  s.materials = a.materials;
  // Triangles grouped by mesh (a mesh's are contiguous), in their order within each.
  std::vector<uint32_t> order(nt);
  std::iota(order.begin(), order.end(), 0u);
  if (!a.mesh_of.empty())
    std::stable_sort(order.begin(), order.end(), [&](uint32_t x, uint32_t y) { return a.mesh_of[x] < a.mesh_of[y]; });
  // The vertices the faces use, renumbered in order of their index.
  std::vector<uint32_t> remap(nv, UINT32_MAX);
  for (uint32_t v : a.triangles) remap[v] = 0;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  uint32_t used = 0;
  for (size_t i = 0; i < nv; ++i) {
    if (remap[i] == UINT32_MAX) continue;
    remap[i] = used++;
    for (int c = 0; c < 3; ++c)
      lo[c] = std::min(lo[c], a.positions[3 * i + size_t(c)]), hi[c] = std::max(hi[c], a.positions[3 * i + size_t(c)]);
  }
  for (int c = 0; c < 3; ++c) s.offset[size_t(c)] = 0.5 * (lo[c] + hi[c]);
  s.positions.resize(used);
  if (!a.normals.empty()) s.normals.resize(used);
  double r2 = 0;
  for (size_t i = 0; i < nv; ++i) {
    if (remap[i] == UINT32_MAX) continue;
    double q[3];
    for (int c = 0; c < 3; ++c) {
      q[c] = a.positions[3 * i + size_t(c)] - s.offset[size_t(c)];
      if (!(std::fabs(q[c]) <= kMaxCoordinate))
        fail(what_at("positions", i) +
             " lies beyond 1e17 of the centre of the geometry, more than float ray tracing can handle");
    }
    s.positions[remap[i]] = float3{float(q[0]), float(q[1]), float(q[2])};
    r2 = std::max(r2, q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    if (!a.normals.empty()) {
      const double n[3] = {a.normals[3 * i], a.normals[3 * i + 1], a.normals[3 * i + 2]};
      const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      // As for OBJ normals: a zero (or not finite) one falls back to the crease rule.
      s.normals[remap[i]] =
          l > 0 && std::isfinite(l) ? float3{float(n[0] / l), float(n[1] / l), float(n[2] / l)} : float3{0, 0, 0};
    }
  }
  s.radius = float(std::sqrt(r2));
  if (!(std::sqrt(r2) >= 1e-18)) fail("the faces span less than 1e-18 units: too small for float arithmetic");
  s.triangles.reserve(nt);
  for (uint32_t t : order) {
    Triangle tri;
    for (int k = 0; k < 3; ++k) {
      tri.v[size_t(k)] = remap[a.triangles[3 * size_t(t) + size_t(k)]];
      tri.n[size_t(k)] = a.normals.empty() ? -1 : int32_t(tri.v[size_t(k)]);
    }
    tri.material = a.material_of.empty() ? 0 : a.material_of[t];
    const uint32_t mesh = a.mesh_of.empty() ? 0 : a.mesh_of[t];
    if (s.meshes.empty() || (!a.mesh_of.empty() && a.mesh_of[order[s.triangles.size() - 1]] != mesh)) {
      Mesh m;
      m.name = mesh < a.mesh_names.size() ? a.mesh_names[mesh] : "mesh" + std::to_string(mesh);
      m.first_tri = uint32_t(s.triangles.size());
      s.meshes.push_back(m);
    }
    tri.mesh = uint32_t(s.meshes.size() - 1);
    s.triangles.push_back(tri);
    ++s.meshes.back().tri_count;
  }
  return res;
}

}  // namespace tpde
