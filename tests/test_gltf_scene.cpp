// glTF 2.0 scenes (issue 17): the light over a floor written as glTF by tinygltf from the loaded
// OBJ, under a two-level node transform, loads to the same scene and solves to the same
// irradiance at every vertex; rotations and mirrors are applied with the winding kept; materials
// become Kd and Ke; malformed files are refused with a message naming the file (exit 1).
#include <gtest/gtest.h>

#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <map>

#include <tpde/tpde.h>

#include "scene/texture.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

// Appends floats or indices as a buffer view and accessor of model g; returns the accessor.
template <class T>
int add_data(tinygltf::Model& g, const std::vector<T>& data, int type, int component) {
  auto& buf = g.buffers[0].data;
  const size_t off = buf.size();
  buf.resize(off + data.size() * sizeof(T));
  std::memcpy(buf.data() + off, data.data(), data.size() * sizeof(T));
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = off;
  v.byteLength = data.size() * sizeof(T);
  g.bufferViews.push_back(v);
  tinygltf::Accessor a;
  a.bufferView = int(g.bufferViews.size() - 1);
  a.componentType = component;
  a.type = type;
  a.count = data.size() / (type == TINYGLTF_TYPE_VEC3 ? 3 : 1);
  if (type == TINYGLTF_TYPE_VEC3 && a.count) {  // POSITION needs min and max
    a.minValues = {1e30, 1e30, 1e30};
    a.maxValues = {-1e30, -1e30, -1e30};
    for (size_t i = 0; i < data.size(); ++i) {
      a.minValues[i % 3] = std::min(a.minValues[i % 3], double(data[i]));
      a.maxValues[i % 3] = std::max(a.maxValues[i % 3], double(data[i]));
    }
  }
  g.accessors.push_back(a);
  return int(g.accessors.size() - 1);
}

// The scene as glTF: each mesh one primitive (its vertices in the order of the scene's), under a
// node `parent` with a child scaled by 2, so local = (world - translation) / 2, exact for the
// dyadic coordinates of the generated scene. Materials: Kd as baseColorFactor, Ke as
// emissiveFactor Ke / 2 with emissiveStrength 2.
tinygltf::Model as_gltf(const Scene& s, const std::array<double, 3>& translation) {
  tinygltf::Model g;
  g.asset.version = "2.0";
  g.buffers.resize(1);
  g.extensionsUsed.push_back("KHR_materials_emissive_strength");
  for (const Material& m : s.materials) {
    tinygltf::Material gm;
    gm.name = m.name;
    gm.pbrMetallicRoughness.baseColorFactor = {m.kd[0], m.kd[1], m.kd[2], 1.0};
    gm.emissiveFactor = {m.ke[0] / 2.0, m.ke[1] / 2.0, m.ke[2] / 2.0};
    tinygltf::Value::Object strength;
    strength["emissiveStrength"] = tinygltf::Value(2.0);
    gm.extensions["KHR_materials_emissive_strength"] = tinygltf::Value(strength);
    g.materials.push_back(gm);
  }
  tinygltf::Node root, child;
  root.translation = {translation[0], translation[1], translation[2]};
  root.children = {1};
  child.scale = {2, 2, 2};
  g.nodes = {root, child};
  for (const Mesh& mesh : s.meshes) {
    std::map<uint32_t, uint32_t> local;  // scene vertex -> primitive vertex, in the scene's order
    for (uint32_t t = mesh.first_tri; t < mesh.first_tri + mesh.tri_count; ++t)
      for (uint32_t v : s.triangles[t].v) local.emplace(v, 0);
    std::vector<float> pos;
    uint32_t k = 0;
    for (auto& [v, l] : local) {
      l = k++;
      for (int c = 0; c < 3; ++c) {
        const double world = double((&s.positions[v].x)[c]) + s.offset[size_t(c)];
        pos.push_back(float((world - translation[size_t(c)]) / 2.0));
      }
    }
    std::vector<uint32_t> idx;
    for (uint32_t t = mesh.first_tri; t < mesh.first_tri + mesh.tri_count; ++t)
      for (uint32_t v : s.triangles[t].v) idx.push_back(local[v]);
    tinygltf::Primitive p;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    p.attributes["POSITION"] = add_data(g, pos, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT);
    p.indices = add_data(g, idx, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
    p.material = int(s.triangles[mesh.first_tri].material);
    tinygltf::Mesh gm;
    gm.name = mesh.name;
    gm.primitives.push_back(p);
    g.meshes.push_back(gm);
    tinygltf::Node n;
    n.mesh = int(g.meshes.size() - 1);
    g.nodes.push_back(n);
    g.nodes[1].children.push_back(int(g.nodes.size() - 1));
  }
  tinygltf::Scene sc;
  sc.nodes = {0};
  g.scenes.push_back(sc);
  g.defaultScene = 0;
  return g;
}

void save(const tinygltf::Model& g, const std::string& path, bool binary) {
  tinygltf::TinyGLTF w;
  ASSERT_TRUE(w.WriteGltfSceneToFile(&g, path, true, true, true, binary));
}

}  // namespace

TEST(GltfScene, LoadsAndSolvesAsTheSameObj) {
  auto dir = test::scratch_dir("gltf-same");
  LightOverFloor lf;
  lf.res = 8;
  write_light_over_floor((dir / "lf.obj").string(), lf);
  const LoadResult obj = load_obj((dir / "lf.obj").string());
  ASSERT_EQ(obj.scene.normals.size(), 0u) << "the comparison assumes no vn";
  for (const bool binary : {true, false}) {
    const std::string path = (dir / (binary ? "lf.glb" : "lf.gltf")).string();
    save(as_gltf(obj.scene, {8.0, -4.0, 2.0}), path, binary);
    const LoadResult gl = load_scene(path);
    const Scene &a = obj.scene, &b = gl.scene;
    ASSERT_EQ(a.positions.size(), b.positions.size());
    ASSERT_EQ(a.triangles.size(), b.triangles.size());
    ASSERT_EQ(a.meshes.size(), b.meshes.size());
    for (int c = 0; c < 3; ++c) EXPECT_EQ(a.offset[size_t(c)], b.offset[size_t(c)]);
    EXPECT_EQ(a.radius, b.radius);
    for (size_t i = 0; i < a.positions.size(); ++i) {
      ASSERT_EQ(a.positions[i].x, b.positions[i].x) << i;
      ASSERT_EQ(a.positions[i].y, b.positions[i].y) << i;
      ASSERT_EQ(a.positions[i].z, b.positions[i].z) << i;
    }
    for (size_t t = 0; t < a.triangles.size(); ++t) {
      ASSERT_EQ(a.triangles[t].v, b.triangles[t].v) << t;
      const Material &ma = a.materials[a.triangles[t].material], &mb = b.materials[b.triangles[t].material];
      ASSERT_EQ(ma.kd, mb.kd) << t;
      ASSERT_EQ(ma.ke, mb.ke) << t;
    }
    Options o;
    o.device = DeviceSpec::parse("cpu");
    o.photons = 50000;
    const Solution sa = solve(a, o), sb = solve(b, o);
    ASSERT_EQ(sa.mesh.size(), sb.mesh.size());
    EXPECT_EQ(sa.irradiance, sb.irradiance);
    EXPECT_EQ(sa.hits, sb.hits);
  }
}

// A 90-degree turn about x turns a face looking along +y to +z. A mirror through the face's own
// plane (scale -1 in y) leaves its corners where they were but turns NORMAL over, and the winding
// is turned over with it (glTF: a transform with a negative determinant reverses the winding).
TEST(GltfScene, RotationsAndMirrorsAreApplied) {
  auto dir = test::scratch_dir("gltf-transform");
  for (const bool mirror : {false, true}) {
    tinygltf::Model g;
    g.asset.version = "2.0";
    g.buffers.resize(1);
    tinygltf::Primitive p;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    // A triangle in the plane y = 0 facing +y (counter-clockwise seen from above).
    p.attributes["POSITION"] =
        add_data(g, std::vector<float>{1, 0, 0, 2, 0, -1, 0, 0, -1}, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT);
    p.attributes["NORMAL"] =
        add_data(g, std::vector<float>{0, 1, 0, 0, 1, 0, 0, 1, 0}, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT);
    tinygltf::Material m;
    m.emissiveFactor = {1, 1, 1};
    g.materials.push_back(m);
    p.material = 0;
    g.meshes.resize(1);
    g.meshes[0].primitives.push_back(p);
    tinygltf::Node n;
    n.mesh = 0;
    // About x by 90 degrees: y -> z, the face now looks along +z.
    n.rotation = {std::sqrt(0.5), 0, 0, std::sqrt(0.5)};
    if (mirror) n.scale = {1, -1, 1};  // first mirrored through its own plane: it looks along -y, then -z
    g.nodes.push_back(n);
    const std::string path = (dir / (mirror ? "m.gltf" : "r.gltf")).string();
    save(g, path, false);
    const LoadResult r = load_scene(path);
    ASSERT_EQ(r.scene.triangles.size(), 1u);
    const float3 fn = r.scene.face_normal(0);
    EXPECT_NEAR(fn.z, mirror ? -1.f : 1.f, 1e-6f);
    const float3 vn = r.scene.normals.at(size_t(r.scene.triangles[0].n[0]));
    EXPECT_NEAR(vn.z, mirror ? -1.f : 1.f, 1e-6f);
    // The first corner (1, 0, 0) stays at x = 1 (about x, nothing moves in x).
    EXPECT_NEAR(r.scene.positions[r.scene.triangles[0].v[0]].x + r.scene.offset[0], 1.0, 1e-6);
    EXPECT_EQ(r.scene.materials[r.scene.triangles[0].material].ke[0], 1.f);
  }
}

// Broken files exit 1 with a one-line message naming the file, and write nothing; a PLY given
// as the scene says what is expected.
TEST(GltfScene, BadFilesAreRefused) {
  auto dir = test::scratch_dir("gltf-bad");
  const std::string d = dir.string();
  test::write_file(dir / "junk.glb", std::string("glTF\x02\0\0\0garbage", 15));
  test::write_file(dir / "bad.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [");
  test::write_file(dir / "empty.gltf", "{\"asset\": {\"version\": \"2.0\"}}");
  test::write_file(dir / "result.ply", "ply\nformat ascii 1.0\nend_header\n");
  // An index beyond the vertices.
  tinygltf::Model g;
  g.asset.version = "2.0";
  g.buffers.resize(1);
  tinygltf::Primitive p;
  p.attributes["POSITION"] =
      add_data(g, std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT);
  p.indices = add_data(g, std::vector<uint32_t>{0, 1, 9}, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
  p.mode = TINYGLTF_MODE_TRIANGLES;
  g.meshes.resize(1);
  g.meshes[0].primitives.push_back(p);
  tinygltf::Node n;
  n.mesh = 0;
  g.nodes.push_back(n);
  save(g, d + "/index.gltf", false);
  const std::pair<const char*, const char*> cases[] = {{"junk.glb", "not a readable glTF"},
                                                       {"bad.gltf", "not a readable glTF"},
                                                       {"empty.gltf", "no geometry"},
                                                       {"index.gltf", "index 9 out of range"},
                                                       {"result.ply", "is a PLY file"}};
  for (const auto& [file, words] : cases) {
    const auto r = test::run_cli("--device cpu --photons 1000 " + d + "/" + file + " -o " + d + "/out.ply");
    EXPECT_EQ(r.status, 1) << file << ": " << r.output;
    EXPECT_NE(r.output.find("tpde-cl: " + d + "/" + file + ": "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(words), std::string::npos) << file << ": " << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "out.ply"));
  }
}

// baseColorTexture times baseColorFactor becomes the texture (sRGB texels scaled in linear light),
// and texture coordinates turn from glTF's v (down from the top) to OBJ's (up from the bottom).
TEST(GltfScene, BaseColorTextureTimesFactor) {
  auto dir = test::scratch_dir("gltf-texture");
  tinygltf::Model g;
  g.asset.version = "2.0";
  g.buffers.resize(1);
  tinygltf::Primitive p;
  p.mode = TINYGLTF_MODE_TRIANGLES;
  p.attributes["POSITION"] =
      add_data(g, std::vector<float>{0, 0, 0, 1, 0, 0, 0, 0, -1}, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT);
  std::vector<float> uv = {0.25f, 0.25f, 0.75f, 0.25f, 0.25f, 1.0f};
  p.attributes["TEXCOORD_0"] = add_data(g, uv, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_FLOAT);
  g.accessors.back().type = TINYGLTF_TYPE_VEC2;
  g.accessors.back().count = 3;
  tinygltf::Image im;
  im.width = 2, im.height = 1, im.component = 4, im.bits = 8, im.pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  im.image = {0, 0, 0, 255, 255, 255, 255, 255};  // black, white
  im.mimeType = "image/png";
  g.images.push_back(im);
  tinygltf::Texture t;
  t.source = 0;
  g.textures.push_back(t);
  tinygltf::Material m;
  m.pbrMetallicRoughness.baseColorFactor = {0.5, 0.5, 0.5, 1};
  m.pbrMetallicRoughness.baseColorTexture.index = 0;
  g.materials.push_back(m);
  p.material = 0;
  g.meshes.resize(1);
  g.meshes[0].primitives.push_back(p);
  tinygltf::Node n;
  n.mesh = 0;
  g.nodes.push_back(n);
  const std::string path = (dir / "tex.gltf").string();
  save(g, path, false);
  const LoadResult r = load_scene(path);
  ASSERT_EQ(r.scene.textures.size(), 1u) << (r.warnings.empty() ? "" : r.warnings[0]);
  const Texture& tex = r.scene.textures[0];
  ASSERT_EQ(tex.width, 2);
  EXPECT_EQ(tex.texels[0], 0);
  EXPECT_NEAR(srgb_to_linear(tex.texels[3]), 0.5, 0.005);  // white times 0.5
  EXPECT_EQ(r.scene.materials[0].kd_map, 0);
  EXPECT_FLOAT_EQ(r.scene.texcoords[size_t(r.scene.triangles[0].t[0])].y, 0.75f);
}
