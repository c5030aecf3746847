// Results read back for re-rendering (`tpde-cl render`): a PLY or glTF file as write_ply and
// write_gltf write it becomes a scene of one mesh and one material over its triangles and a
// solution holding its vertices' irradiance and radiosity, both sides, and the exposure its
// colours were made with. What the file does not hold (textures, glass, which faces emit) the
// re-render does without: it shows each vertex's radiosity.
#include <tpde/load.h>
#include <tpde/output.h>

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "output/ply_reader.h"

namespace tpde {
namespace {

// The one-mesh scene and the solution's arrays from world positions (double) and triangles.
void assemble(const std::string& path, const std::vector<double>& world, const std::vector<float3>& normals,
              std::vector<std::array<uint32_t, 3>> tris, SavedResult& r) {
  const size_t n = world.size() / 3;
  if (n == 0 || tris.empty()) throw InputError(path, 0, "the result holds no triangles");
  for (const auto& t : tris)
    for (uint32_t v : t)
      if (v >= n) throw InputError(path, 0, "a face names vertex " + std::to_string(v) + " of " + std::to_string(n));
  Scene& s = r.scene;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      const double x = world[3 * i + size_t(c)];
      if (!std::isfinite(x) || std::fabs(x) > 1e17) throw InputError(path, 0, "a vertex position is not finite or beyond 1e17");
      lo[c] = std::min(lo[c], x), hi[c] = std::max(hi[c], x);
    }
  for (int c = 0; c < 3; ++c) s.offset[size_t(c)] = 0.5 * (lo[c] + hi[c]);
  double r2 = 0;
  SampleMesh& m = r.solution.mesh;
  for (size_t i = 0; i < n; ++i) {
    const double q[3] = {world[3 * i] - s.offset[0], world[3 * i + 1] - s.offset[1], world[3 * i + 2] - s.offset[2]};
    s.positions.push_back(float3{float(q[0]), float(q[1]), float(q[2])});
    r2 = std::max(r2, q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
  }
  s.radius = float(std::sqrt(r2));
  if (!(s.radius > 0)) throw InputError(path, 0, "the result's vertices all coincide");
  Material mat;
  mat.name = "result";
  s.materials.push_back(mat);
  for (uint32_t t = 0; t < tris.size(); ++t) {
    Triangle tri;
    tri.v = tris[t];
    tri.n = {-1, -1, -1};
    tri.material = 0;
    tri.mesh = 0;
    s.triangles.push_back(tri);
  }
  s.meshes.push_back(Mesh{"result", 0, uint32_t(tris.size())});
  m.pos = s.positions;
  m.nrm = normals;
  m.mesh.assign(n, 0);
  m.material.assign(n, 0);
  m.tris = std::move(tris);
  m.uv.assign(m.tris.size(), {});
  Solution& sol = r.solution;
  sol.two_sided.assign(n, 0);
  for (size_t v = 0; v < n; ++v)
    for (int c = 0; c < 3; ++c)
      if (sol.irradiance_back[v][size_t(c)] != 0 || sol.radiosity_back[v][size_t(c)] != 0) sol.two_sided[v] = 1;
}

SavedResult read_ply_result(const std::string& path) {
  PlyFile f;
  try {
    f = read_ply(path);
  } catch (const std::runtime_error& e) {
    throw InputError(path, 0, std::string("not a readable result PLY: ") + e.what());
  }
  SavedResult r;
  const char* need[] = {"x", "y", "z", "nx", "ny", "nz", "irradiance_r", "irradiance_g", "irradiance_b",
                        "radiosity_r", "radiosity_g", "radiosity_b"};
  for (const char* p : need)
    if (!f.has_vertex_property(p)) throw InputError(path, 0, std::string("not a tpde-cl result: no vertex property '") + p + "'");
  const size_t n = f.vertex.at("x").size();
  std::vector<double> world(3 * n);
  std::vector<float3> nrm(n);
  Solution& sol = r.solution;
  sol.irradiance.resize(n), sol.radiosity.resize(n), sol.irradiance_back.resize(n), sol.radiosity_back.resize(n);
  const bool back = f.has_vertex_property("back_irradiance_r") && f.has_vertex_property("back_radiosity_r");
  const char* ch[3] = {"r", "g", "b"};
  for (size_t v = 0; v < n; ++v) {
    for (int c = 0; c < 3; ++c) {
      world[3 * v + size_t(c)] = f.vertex.at(std::string(1, "xyz"[c]))[v];
      sol.irradiance[v][size_t(c)] = f.vertex.at(std::string("irradiance_") + ch[c])[v];
      sol.radiosity[v][size_t(c)] = f.vertex.at(std::string("radiosity_") + ch[c])[v];
      sol.irradiance_back[v][size_t(c)] = back ? f.vertex.at(std::string("back_irradiance_") + ch[c])[v] : 0.0;
      sol.radiosity_back[v][size_t(c)] = back ? f.vertex.at(std::string("back_radiosity_") + ch[c])[v] : 0.0;
    }
    nrm[v] = float3{float(f.vertex.at("nx")[v]), float(f.vertex.at("ny")[v]), float(f.vertex.at("nz")[v])};
  }
  std::vector<std::array<uint32_t, 3>> tris;
  for (const auto& face : f.faces) {
    if (face.size() < 3) throw InputError(path, 0, "a face has fewer than 3 corners");
    for (size_t k = 1; k + 1 < face.size(); ++k) {  // fanned, as write_ply writes triangles
      if (face[0] < 0 || face[k] < 0 || face[k + 1] < 0) throw InputError(path, 0, "a face names a negative vertex");
      tris.push_back({uint32_t(face[0]), uint32_t(face[k]), uint32_t(face[k + 1])});
    }
  }
  for (const std::string& c : f.comments) {
    std::istringstream in(c);
    std::string key;
    double x = 0;
    if (in >> key && key == "camera") {
      try {
        r.scene.camera = parse_camera(c.substr(7));
      } catch (const std::invalid_argument&) {  // not ours: the default view instead
      }
    } else if (key == "exposure" && in >> x && x > 0 && std::isfinite(x)) {
      r.exposure = x;
    }
  }
  assemble(path, world, nrm, std::move(tris), r);
  return r;
}

// A float VEC3 attribute of the glTF result (write_gltf's layout: tightly packed or strided).
std::vector<float> vec3(const std::string& path, const tinygltf::Model& g, const tinygltf::Primitive& p,
                        const std::string& name, size_t count) {
  const auto it = p.attributes.find(name);
  if (it == p.attributes.end()) return {};
  const tinygltf::Accessor& a = g.accessors.at(size_t(it->second));
  if (a.type != TINYGLTF_TYPE_VEC3 || a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || a.bufferView < 0 ||
      (count && a.count != count))
    throw InputError(path, 0, name + " is not a float VEC3 attribute of the vertex count");
  const tinygltf::BufferView& v = g.bufferViews.at(size_t(a.bufferView));
  const auto& buf = g.buffers.at(size_t(v.buffer)).data;
  const size_t stride = v.byteStride ? v.byteStride : 12;
  if (a.count && (v.byteOffset + a.byteOffset + (a.count - 1) * stride + 12 > buf.size() ||
                  a.byteOffset + (a.count - 1) * stride + 12 > v.byteLength))
    throw InputError(path, 0, name + " reaches beyond its buffer");
  std::vector<float> out(3 * a.count);
  for (size_t i = 0; i < a.count; ++i) std::memcpy(&out[3 * i], buf.data() + v.byteOffset + a.byteOffset + i * stride, 12);
  return out;
}

SavedResult read_gltf_result(const std::string& path) {
  tinygltf::Model g;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  const bool ok = ext == ".glb" ? loader.LoadBinaryFromFile(&g, &err, &warn, path)
                                : loader.LoadASCIIFromFile(&g, &err, &warn, path);
  if (!ok) throw InputError(path, 0, "not a readable glTF 2.0 file: " + err.substr(0, err.find('\n')));
  if (g.meshes.size() != 1 || g.meshes[0].primitives.size() != 1 || g.nodes.empty())
    throw InputError(path, 0, "not a tpde-cl result: expected one mesh of one primitive");
  const tinygltf::Primitive& p = g.meshes[0].primitives[0];
  const std::vector<float> pos = vec3(path, g, p, "POSITION", 0);
  const size_t n = pos.size() / 3;
  const std::vector<float> nrm = vec3(path, g, p, "NORMAL", n), irr = vec3(path, g, p, "_IRRADIANCE", n),
                           rad = vec3(path, g, p, "_RADIOSITY", n), birr = vec3(path, g, p, "_BACK_IRRADIANCE", n),
                           brad = vec3(path, g, p, "_BACK_RADIOSITY", n);
  if (nrm.empty() || irr.empty() || rad.empty())
    throw InputError(path, 0, "not a tpde-cl result: it needs POSITION, NORMAL, _IRRADIANCE and _RADIOSITY");
  const std::vector<double>& t = g.nodes[0].translation;
  SavedResult r;
  Solution& sol = r.solution;
  sol.irradiance.resize(n), sol.radiosity.resize(n), sol.irradiance_back.resize(n), sol.radiosity_back.resize(n);
  std::vector<double> world(3 * n);
  std::vector<float3> normals(n);
  for (size_t v = 0; v < n; ++v) {
    for (size_t c = 0; c < 3; ++c) {
      world[3 * v + c] = double(pos[3 * v + c]) + (t.size() == 3 ? t[c] : 0.0);
      sol.irradiance[v][c] = irr[3 * v + c];
      sol.radiosity[v][c] = rad[3 * v + c];
      sol.irradiance_back[v][c] = birr.empty() ? 0.0 : birr[3 * v + c];
      sol.radiosity_back[v][c] = brad.empty() ? 0.0 : brad[3 * v + c];
    }
    normals[v] = float3{nrm[3 * v], nrm[3 * v + 1], nrm[3 * v + 2]};
  }
  if (p.indices < 0) throw InputError(path, 0, "not a tpde-cl result: no indices");
  const tinygltf::Accessor& ia = g.accessors.at(size_t(p.indices));
  const tinygltf::BufferView& iv = g.bufferViews.at(size_t(ia.bufferView));
  const auto& ib = g.buffers.at(size_t(iv.buffer)).data;
  if (ia.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT || ia.count % 3 ||
      iv.byteOffset + ia.byteOffset + ia.count * 4 > ib.size())
    throw InputError(path, 0, "not a tpde-cl result: indices are not 32-bit triangles within the buffer");
  std::vector<std::array<uint32_t, 3>> tris(ia.count / 3);
  std::memcpy(tris.data(), ib.data() + iv.byteOffset + ia.byteOffset, ia.count * 4);
  if (g.asset.extras.Has("tpde_exposure")) r.exposure = g.asset.extras.Get("tpde_exposure").GetNumberAsDouble();
  if (g.asset.extras.Has("tpde_camera") && g.asset.extras.Get("tpde_camera").IsString()) {
    try {
      r.scene.camera = parse_camera(g.asset.extras.Get("tpde_camera").Get<std::string>());
    } catch (const std::invalid_argument&) {
    }
  }
  assemble(path, world, normals, std::move(tris), r);
  return r;
}

}  // namespace

SavedResult read_result(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".glb" || ext == ".gltf") return read_gltf_result(path);
  return read_ply_result(path);
}

}  // namespace tpde
