// glTF 2.0 output: the sample mesh as one triangle primitive whose node carries the scene's
// centre as its translation (positions stay relative to it, as floats are precise there), with
// POSITION, NORMAL, COLOR_0 (linear, as glTF colours are: the lit side's exposed radiance, clamped
// to [0, 1]) and the solution as custom attributes (_IRRADIANCE, _RADIOSITY, _IRRADIANCE_STDERR,
// _IRRADIANCE_BIAS, with --sh _SH1_0 .. _SH1_3, and, where some vertex has a back side, the same
// prefixed _BACK). The material is unlit
// (KHR_materials_unlit), so that viewers show the bake as it is instead of lighting it again.
#include <tpde/output.h>

#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "output/mesh_values.h"
#include "trace/light_groups.h"

namespace tpde {
namespace {

// Appends `floats` (count elements of `width` floats) to the buffer as a view and an accessor;
// returns the accessor.
int add_floats(tinygltf::Model& g, const std::vector<float>& floats, int width, bool min_max = false) {
  auto& buf = g.buffers[0].data;
  const size_t offset = buf.size();
  buf.resize(offset + floats.size() * sizeof(float));
  std::memcpy(buf.data() + offset, floats.data(), floats.size() * sizeof(float));
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = floats.size() * sizeof(float);
  view.target = TINYGLTF_TARGET_ARRAY_BUFFER;
  g.bufferViews.push_back(view);
  tinygltf::Accessor acc;
  acc.bufferView = int(g.bufferViews.size() - 1);
  acc.byteOffset = 0;
  acc.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  acc.count = floats.size() / size_t(width);
  acc.type = width == 3 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_SCALAR;
  if (min_max && acc.count > 0) {  // required for POSITION
    acc.minValues.assign(size_t(width), INFINITY);
    acc.maxValues.assign(size_t(width), -INFINITY);
    for (size_t i = 0; i < floats.size(); ++i) {
      acc.minValues[i % size_t(width)] = std::min(acc.minValues[i % size_t(width)], double(floats[i]));
      acc.maxValues[i % size_t(width)] = std::max(acc.maxValues[i % size_t(width)], double(floats[i]));
    }
  }
  g.accessors.push_back(acc);
  return int(g.accessors.size() - 1);
}

std::vector<float> per_vertex(const std::vector<std::array<double, 3>>& values) {
  std::vector<float> f;
  f.reserve(3 * values.size());
  for (const auto& v : values) f.insert(f.end(), {float(v[0]), float(v[1]), float(v[2])});
  return f;
}

}  // namespace

void write_gltf(std::ostream& out, const Scene& scene, const Solution& sol, bool binary, double exposure,
                const ResultView& view) {
  const SampleMesh& m = sol.mesh;
  require_float_range(sol, "glTF");
  if (m.size() == 0 || m.tris.empty()) throw std::runtime_error("glTF output needs at least one triangle");
  tinygltf::Model g;
  g.asset.version = "2.0";
  g.asset.generator = "tpde-cl";
  g.buffers.resize(1);
  g.extensionsUsed.push_back("KHR_materials_unlit");
  tinygltf::Value::Object extras;  // read back by `tpde-cl render`
  const double colour_exposure = exposure > 0 ? exposure : auto_exposure(scene, sol);
  extras["tpde_exposure"] = tinygltf::Value(colour_exposure);
  const std::optional<Camera>& camera = view.camera ? view.camera : scene.camera;
  if (camera) extras["tpde_camera"] = tinygltf::Value(format_camera(*camera));
  if (view.image_exposure > 0) extras["tpde_image_exposure"] = tinygltf::Value(view.image_exposure);
  if (!sol.groups.empty()) {  // their names, in order: the attributes hold them in capitals
    tinygltf::Value::Array names;
    for (const Solution::Group& lg : sol.groups) names.push_back(tinygltf::Value(lg.name));
    extras["tpde_light_groups"] = tinygltf::Value(names);
  }
  g.asset.extras = tinygltf::Value(extras);

  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  std::vector<float> pos, nrm, colour;
  const double scale = colour_exposure / M_PI;
  for (size_t v = 0; v < m.size(); ++v) {
    pos.insert(pos.end(), {m.pos[v].x, m.pos[v].y, m.pos[v].z});
    nrm.insert(nrm.end(), {m.nrm[v].x, m.nrm[v].y, m.nrm[v].z});
    const auto lit = lit_side(sol, v);
    for (int c = 0; c < 3; ++c) colour.push_back(float(std::clamp(lit[c] * scale, 0.0, 1.0)));
  }
  prim.attributes["POSITION"] = add_floats(g, pos, 3, true);
  prim.attributes["NORMAL"] = add_floats(g, nrm, 3);
  prim.attributes["COLOR_0"] = add_floats(g, colour, 3);
  prim.attributes["_IRRADIANCE"] = add_floats(g, per_vertex(sol.irradiance), 3);
  prim.attributes["_RADIOSITY"] = add_floats(g, per_vertex(sol.radiosity), 3);
  const bool errors = sol.irradiance_stderr.size() == m.size();
  if (errors) prim.attributes["_IRRADIANCE_STDERR"] = add_floats(g, per_vertex(sol.irradiance_stderr), 3);
  const bool biases = sol.irradiance_bias.size() == m.size();
  if (biases) prim.attributes["_IRRADIANCE_BIAS"] = add_floats(g, per_vertex(sol.irradiance_bias), 3);
  if (has_glass(scene, m)) {
    std::vector<float> t;
    t.reserve(3 * m.size());
    for (uint32_t k : m.material)
      t.insert(t.end(), scene.materials[k].transmit.begin(), scene.materials[k].transmit.end());
    prim.attributes["_TRANSMITTANCE"] = add_floats(g, t, 3);
  }
  const bool backs = std::find(sol.two_sided.begin(), sol.two_sided.end(), uint8_t(1)) != sol.two_sided.end();
  if (backs) {
    prim.attributes["_BACK_IRRADIANCE"] = add_floats(g, per_vertex(sol.irradiance_back), 3);
    prim.attributes["_BACK_RADIOSITY"] = add_floats(g, per_vertex(sol.radiosity_back), 3);
    if (errors) prim.attributes["_BACK_IRRADIANCE_STDERR"] = add_floats(g, per_vertex(sol.irradiance_stderr_back), 3);
    if (biases) prim.attributes["_BACK_IRRADIANCE_BIAS"] = add_floats(g, per_vertex(sol.irradiance_bias_back), 3);
  }
  // Each light group's, the attribute named after it in capitals (_IRRADIANCE_LAMPA).
  for (const Solution::Group& lg : sol.groups) {
    std::string n = group_property_name(lg.name);
    for (char& c : n) c = char(std::toupper(static_cast<unsigned char>(c)));
    prim.attributes["_IRRADIANCE_" + n] = add_floats(g, per_vertex(lg.irradiance), 3);
    prim.attributes["_RADIOSITY_" + n] = add_floats(g, per_vertex(lg.radiosity), 3);
    prim.attributes["_IRRADIANCE_STDERR_" + n] = add_floats(g, per_vertex(lg.irradiance_stderr), 3);
    if (!backs) continue;
    prim.attributes["_BACK_IRRADIANCE_" + n] = add_floats(g, per_vertex(lg.irradiance_back), 3);
    prim.attributes["_BACK_RADIOSITY_" + n] = add_floats(g, per_vertex(lg.radiosity_back), 3);
    prim.attributes["_BACK_IRRADIANCE_STDERR_" + n] = add_floats(g, per_vertex(lg.irradiance_stderr_back), 3);
  }
  // With --sh, each L1 coefficient as an RGB attribute (Solution::sh's order): _SH1_0 .. _SH1_3.
  if (!sol.sh.empty())
    for (int k = 0; k < 4; ++k) {
      std::vector<std::array<double, 3>> f(m.size()), b(m.size());
      for (size_t v = 0; v < m.size(); ++v) f[v] = sol.sh[v][size_t(k)], b[v] = sol.sh_back[v][size_t(k)];
      prim.attributes["_SH1_" + std::to_string(k)] = add_floats(g, per_vertex(f), 3);
      if (backs) prim.attributes["_BACK_SH1_" + std::to_string(k)] = add_floats(g, per_vertex(b), 3);
    }

  {  // indices
    auto& buf = g.buffers[0].data;
    const size_t offset = buf.size(), bytes = m.tris.size() * 3 * sizeof(uint32_t);
    buf.resize(offset + bytes);
    std::memcpy(buf.data() + offset, m.tris.data(), bytes);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = offset;
    view.byteLength = bytes;
    view.target = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;
    g.bufferViews.push_back(view);
    tinygltf::Accessor acc;
    acc.bufferView = int(g.bufferViews.size() - 1);
    acc.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    acc.count = m.tris.size() * 3;
    acc.type = TINYGLTF_TYPE_SCALAR;
    g.accessors.push_back(acc);
    prim.indices = int(g.accessors.size() - 1);
  }

  tinygltf::Material mat;
  mat.name = "tpde-bake";
  mat.doubleSided = true;
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 1.0;
  mat.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object());
  g.materials.push_back(mat);
  prim.material = 0;

  tinygltf::Mesh mesh;
  mesh.name = scene.path.empty() ? std::string("tpde") : std::filesystem::path(scene.path).stem().string();
  mesh.primitives.push_back(prim);
  g.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  node.translation = {scene.offset[0], scene.offset[1], scene.offset[2]};
  g.nodes.push_back(node);
  tinygltf::Scene sc;
  sc.nodes.push_back(0);
  g.scenes.push_back(sc);
  g.defaultScene = 0;

  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&g, out, /*prettyPrint=*/!binary, binary))
    throw std::runtime_error("glTF encoding failed");
}

}  // namespace tpde
