// glTF files built to be misread (issue 35): what tinygltf would crash on, expand without bound,
// convert silently or read from the wrong file is refused with an InputError naming the file and
// the glTF element, or read right: JSON nested 20,000 deep, nodes that form a DAG or a cycle,
// unsupported required extensions, indices beyond int or not integers, negative offsets, arrays
// of the wrong length, buffer uris naming folders, and percent-encoded uris (the inputs an output
// must not replace are the decoded files).
#include <gtest/gtest.h>

#include <stb/stb_image_write.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <set>

#include <nlohmann/json.hpp>

#include <tpde/load.h>

#include "test_util.h"

using namespace tpde;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

// The 48 bytes of the scene's buffer: three float corners (0,0,0) (s,0,0) (0,0,-s), then the
// 32-bit indices 0 1 2.
std::string triangle_bytes(float s = 1) {
  const float pos[9] = {0, 0, 0, s, 0, 0, 0, 0, -s};
  const uint32_t idx[3] = {0, 1, 2};
  std::string b(48, '\0');
  std::memcpy(b.data(), pos, 36);
  std::memcpy(b.data() + 36, idx, 12);
  return b;
}

// One emitting triangle (Kd 0.5, Ke 1) under one node, its buffer the file `bin_uri` names.
json base_gltf(const std::string& bin_uri = "tri.bin") {
  json j = json::parse(R"({
    "asset": {"version": "2.0"},
    "scene": 0,
    "scenes": [{"nodes": [0]}],
    "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
    "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1]}, "emissiveFactor": [1, 1, 1]}],
    "accessors": [
      {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, -1], "max": [1, 0, 0]},
      {"bufferView": 1, "componentType": 5125, "count": 3, "type": "SCALAR"}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 12}],
    "buffers": [{"uri": "", "byteLength": 48}]
  })");
  j["buffers"][0]["uri"] = bin_uri;
  return j;
}

// A scratch folder holding tri.bin.
fs::path scene_dir(const std::string& name) {
  const fs::path dir = test::scratch_dir("gltf-hostile-" + name);
  test::write_file(dir / "tri.bin", triangle_bytes());
  return dir;
}

// A GLB of the JSON text (padded with spaces), with no BIN chunk.
std::string glb(std::string text) {
  while (text.size() % 4) text += ' ';
  std::string out = "glTF";
  const auto u32 = [&](uint32_t x) { out.append(reinterpret_cast<const char*>(&x), 4); };
  u32(2);
  u32(uint32_t(20 + text.size()));
  u32(uint32_t(text.size()));
  u32(0x4E4F534A);
  return out + text;
}

// Expects load_scene to throw an InputError whose message begins with "path: element: " (or
// "path:line: " for a line) and holds `words`, on one line.
void expect_refused(const std::string& path, const std::string& element, const std::string& words, long line = 0) {
  try {
    load_scene(path);
    ADD_FAILURE() << "no error for " << path << " (expected " << element << ": " << words << ")";
  } catch (const InputError& e) {
    const std::string what = e.what();
    const std::string head =
        path + (line ? ":" + std::to_string(line) : "") + ": " + (element.empty() ? "" : element + ": ");
    EXPECT_EQ(what.rfind(head, 0), 0u) << what << "\n  expected to begin with: " << head;
    EXPECT_NE(what.find(words), std::string::npos) << what << "\n  expected: " << words;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << ": not an InputError: " << e.what();
  }
}

// `depth` nested arrays around a 0.
std::string nested(int depth) { return std::string(size_t(depth), '[') + "0" + std::string(size_t(depth), ']'); }

// The base scene with asset.extras set to `extras` (raw JSON text) on a line of its own.
std::string with_extras(const std::string& extras) {
  json j = base_gltf();
  j["asset"]["extras"] = "@EXTRAS@";
  std::string text = j.dump();
  text.replace(text.find("\"@EXTRAS@\""), 10, "\n" + extras + "\n");
  return text;
}

}  // namespace

// The scene the other tests break loads as written: one triangle, Kd 0.5, Ke 1.
TEST(GltfHostile, TheBaseSceneLoads) {
  const fs::path dir = scene_dir("base");
  const std::string path = test::write_file(dir / "s.gltf", base_gltf().dump());
  const LoadResult r = load_scene(path);
  ASSERT_EQ(r.scene.triangles.size(), 1u);
  EXPECT_EQ(r.scene.materials[r.scene.triangles[0].material].kd, (std::array<float, 3>{0.5f, 0.5f, 0.5f}));
  EXPECT_EQ(r.scene.materials[r.scene.triangles[0].material].ke, (std::array<float, 3>{1.f, 1.f, 1.f}));
  EXPECT_TRUE(r.warnings.empty()) << r.warnings[0];
}

// asset.extras nesting 20,000 arrays overflowed the stack in tinygltf's recursive conversion
// (SIGSEGV); the nesting is now counted on the text, outside strings, before any parser runs:
// 256 levels in all load, 257 are refused naming the line, in a .gltf and in a GLB's JSON chunk.
TEST(GltfHostile, DeepJsonNestingIsRefusedBeforeParsing) {
  const fs::path dir = scene_dir("depth");
  const std::string d = dir.string();
  test::write_file(dir / "deep.gltf", with_extras(nested(20000)));
  test::write_file(dir / "deep.glb", glb(with_extras(nested(20000))));
  for (const char* file : {"deep.gltf", "deep.glb"}) {
    const auto r = test::run_cli("--device cpu --photons 1000 " + d + "/" + file + " -o " + d + "/out.ply");
    EXPECT_EQ(r.status, 1) << file << ": " << r.output;
    EXPECT_NE(r.output.find("tpde-cl: " + d + "/" + file + ":"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("deeper than 256 levels"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out.ply"));
  }
  // The root object and asset are two levels: 254 more make 256.
  EXPECT_NO_THROW(load_scene(test::write_file(dir / "d256.gltf", with_extras(nested(254)))));
  expect_refused(test::write_file(dir / "d257.gltf", with_extras(nested(255))), "",
                 "its JSON nests arrays and objects deeper than 256 levels", 2);
  expect_refused(test::write_file(dir / "d257.glb", glb(with_extras(nested(255)))), "",
                 "its JSON chunk nests arrays and objects deeper than 256 levels");
  // Brackets in strings, an escaped quote among them, are not nesting.
  const LoadResult r = load_scene(test::write_file(dir / "s.gltf", with_extras("\"\\\"" + nested(20000) + "\"")));
  EXPECT_EQ(r.scene.triangles.size(), 1u);
}

// Node i with children [i+1, i+1] made 2^10 instances of one triangle here (2^16 took 64 s and
// 556 MB, 2^30 ran out of memory): glTF's nodes form disjoint strict trees, so a node listed twice,
// with two parents, its own child or ancestor, or a scene root that is a child, is refused naming it.
TEST(GltfHostile, NodesMustFormDisjointTrees) {
  const fs::path dir = scene_dir("dag");
  json dag = base_gltf();
  dag["nodes"] = json::array();
  for (int i = 0; i < 10; ++i) dag["nodes"].push_back({{"children", {i + 1, i + 1}}});
  dag["nodes"].push_back({{"mesh", 0}});
  expect_refused(test::write_file(dir / "dag.gltf", dag.dump()), "nodes[0].children[1]", "1 is listed twice");

  json diamond = base_gltf();
  diamond["nodes"] = json::parse(R"([{"children": [1, 2]}, {"children": [3]}, {"children": [3]}, {"mesh": 0}])");
  expect_refused(test::write_file(dir / "diamond.gltf", diamond.dump()), "nodes[3]",
                 "is a child of both nodes[1] and nodes[2]: glTF nodes form disjoint trees");

  json own = base_gltf();
  own["nodes"] = json::parse(R"([{"mesh": 0, "children": [0]}])");
  expect_refused(test::write_file(dir / "own.gltf", own.dump()), "nodes[0]", "is its own child");

  json cycle = base_gltf();
  cycle["nodes"] = json::parse(R"([{"mesh": 0, "children": [1]}, {"children": [0]}])");
  expect_refused(test::write_file(dir / "cycle.gltf", cycle.dump()), "nodes[0]",
                 "is its own ancestor: its children form a cycle");
  cycle.erase("scene"), cycle.erase("scenes");  // no scene: the roots are the nodes without a parent
  expect_refused(test::write_file(dir / "cycle-noscene.gltf", cycle.dump()), "nodes[0]", "is its own ancestor");

  json root = base_gltf();
  root["scenes"][0]["nodes"] = {0, 1};
  root["nodes"] = json::parse(R"([{"children": [1]}, {"mesh": 0}])");
  expect_refused(test::write_file(dir / "root.gltf", root.dump()), "scenes[0].nodes[1]",
                 "nodes[1] is a child of nodes[0], not a root");

  json twice = base_gltf();
  twice["scenes"][0]["nodes"] = {0, 0};
  expect_refused(test::write_file(dir / "twice.gltf", twice.dump()), "scenes[0].nodes[1]", "0 is listed twice");
}

// A strict tree may still place one mesh many times: 200 nodes each placing 2^20 triangles (a 3 MB
// buffer of byte indices) would be 209,715,200 triangles, beyond what a 2 GiB file holds without
// instancing (2^31 / 12 = 178,956,970 triangles of 32-bit indices); it is counted before anything
// is expanded and refused.
TEST(GltfHostile, InstancesAreCountedBeforeExpanding) {
  const fs::path dir = scene_dir("instances");
  const size_t tris = size_t(1) << 20;
  std::string bin = triangle_bytes().substr(0, 36);
  for (size_t i = 0; i < 3 * tris; ++i) bin += char(i % 3);
  test::write_file(dir / "big.bin", bin);
  json j = base_gltf("big.bin");
  j["buffers"][0]["byteLength"] = bin.size();
  j["bufferViews"][1] = {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 3 * tris}};
  j["accessors"][1] = {{"bufferView", 1}, {"componentType", 5121}, {"count", 3 * tris}, {"type", "SCALAR"}};
  j["nodes"] = json::array();
  j["scenes"][0]["nodes"] = json::array();
  for (int i = 0; i < 200; ++i) {
    j["nodes"].push_back({{"mesh", 0}});
    j["scenes"][0]["nodes"].push_back(i);
  }
  expect_refused(
      test::write_file(dir / "many.gltf", j.dump()), "",
      "the default scene places more than 178956970 triangles or 178956970 vertices (at 171 mesh instances)");
  // One instance is within the cap and loads (the file is otherwise right).
  j["scenes"][0]["nodes"] = {0};
  EXPECT_EQ(load_scene(test::write_file(dir / "one.gltf", j.dump())).scene.triangles.size(), tris);
}

// extensionsRequired naming an extension this loader does not read (the specular-glossiness
// diffuseFactor, read as Kd = 1) is refused naming each; the one it reads is accepted and applied.
TEST(GltfHostile, UnsupportedRequiredExtensionsAreRefused) {
  const fs::path dir = scene_dir("extensions");
  json sg = base_gltf();
  sg["extensionsUsed"] = {"KHR_materials_pbrSpecularGlossiness", "KHR_texture_transform"};
  sg["extensionsRequired"] = sg["extensionsUsed"];
  sg["materials"][0] =
      json::parse(R"({"extensions": {"KHR_materials_pbrSpecularGlossiness": {"diffuseFactor": [0.2, 0.2, 0.2, 1]}}})");
  expect_refused(
      test::write_file(dir / "sg.gltf", sg.dump()), "extensionsRequired",
      "the file needs KHR_materials_pbrSpecularGlossiness, KHR_texture_transform, which this loader does not "
      "read (it reads KHR_lights_punctual, KHR_materials_emissive_strength)");

  json es = base_gltf();
  es["extensionsUsed"] = {"KHR_materials_emissive_strength"};
  es["extensionsRequired"] = es["extensionsUsed"];
  es["materials"][0]["emissiveFactor"] = {1, 0.5, 0.25};
  es["materials"][0]["extensions"] = {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4}}}};
  const LoadResult r = load_scene(test::write_file(dir / "es.gltf", es.dump()));
  EXPECT_EQ(r.scene.materials[0].ke, (std::array<float, 3>{4.f, 2.f, 1.f}));

  // Punctual lights (Blender requires the extension when it exports any) are left out, saying so;
  // the rest of the file reads as without them.
  json lp = base_gltf();
  lp["extensionsUsed"] = {"KHR_lights_punctual"};
  lp["extensionsRequired"] = lp["extensionsUsed"];
  lp["extensions"] = json::parse(R"({"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 100}]}})");
  const LoadResult lit = load_scene(test::write_file(dir / "lp.gltf", lp.dump()));
  EXPECT_EQ(lit.scene.triangles.size(),
            load_scene(test::write_file(dir / "plain.gltf", base_gltf().dump())).scene.triangles.size());
  bool said = false;
  for (const auto& w : lit.warnings)
    said = said || w.find("1 KHR_lights_punctual light is left out") != std::string::npos;
  EXPECT_TRUE(said);
}

// Values tinygltf converted silently (an index of 2^31 or 2^40 truncated to int, 1.5 dropped, a
// negative offset ignored, a 15-number matrix or 3-number colour skipped) and values the glTF
// 2.0 schema forbids are refused, each naming the element.
TEST(GltfHostile, InvalidValuesAreRefusedNamingTheElement) {
  const fs::path dir = scene_dir("values");
  struct Case {
    std::function<void(json&)> edit;
    const char* element;
    const char* words;
  };
  const Case cases[] = {
      {[](json& j) { j["nodes"][0]["mesh"] = 2147483648ll; }, "nodes[0].mesh",
       "2147483648 is not an index of meshes (1 defined)"},
      {[](json& j) { j["meshes"][0]["primitives"][0].erase("attributes"); }, "meshes[0].primitives[0]",
       "no attributes"},
      {[](json& j) { j["meshes"][0]["primitives"][0]["attributes"] = json::object(); }, "meshes[0].primitives[0]",
       "no attributes"},
      {[](json& j) { j["meshes"][0]["primitives"] = json::array(); }, "meshes[0].primitives",
       "must be an array of at least one primitive"},
      {[](json& j) { j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 1ll << 40; },
       "meshes[0].primitives[0].attributes.POSITION", "1099511627776 is not an index of accessors (2 defined)"},
      {[](json& j) { j["meshes"][0]["primitives"][0]["indices"] = 1.5; }, "meshes[0].primitives[0].indices",
       "must be an index of accessors, not 1.5"},
      {[](json& j) { j["meshes"][0]["primitives"][0]["mode"] = 4.0; }, "meshes[0].primitives[0].mode",
       "must be an integer, not 4.0"},
      {[](json& j) { j["accessors"][1]["componentType"] = 5126; }, "meshes[0].primitives[0].indices",
       "accessor 1 must hold unsigned bytes, shorts or ints, not normalized"},
      {[](json& j) { j["accessors"][0]["normalized"] = true; }, "accessors[0].normalized",
       "must not be true for unsigned ints or floats"},
      {[](json& j) { j["bufferViews"][0]["byteOffset"] = -4; }, "bufferViews[0].byteOffset",
       "-4 is out of range (0 to 2147483648)"},
      {[](json& j) { j["bufferViews"][0]["byteStride"] = -12; }, "bufferViews[0].byteStride",
       "-12 is out of range (4 to 252)"},
      {[](json& j) { j["bufferViews"][0]["byteStride"] = 6; }, "bufferViews[0].byteStride", "must be a multiple of 4"},
      {[](json& j) { j["accessors"][0]["byteOffset"] = -12; }, "accessors[0].byteOffset", "-12 is out of range"},
      {[](json& j) { j["accessors"][0]["count"] = 0; }, "accessors[0].count", "0 is out of range (1 to 2147483648)"},
      {[](json& j) { j["buffers"][0]["byteLength"] = 1ll << 40; }, "buffers[0].byteLength",
       "1099511627776 is out of range"},
      {[](json& j) { j["nodes"][0]["matrix"] = std::vector<double>(15, 0.0); }, "nodes[0].matrix",
       "must hold 16 numbers, not 15"},
      {[](json& j) { j["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 2}; }, "nodes[0].matrix",
       "its last row must be 0 0 0 1"},
      {[](json& j) {
         j["nodes"][0]["translation"] = {1, 2};
       },
       "nodes[0].translation", "must hold 3 numbers, not 2"},
      {[](json& j) {
         j["nodes"][0]["rotation"] = {0, 0, 0, 0.5};
       },
       "nodes[0].rotation", "must be a unit quaternion"},
      {[](json& j) {
         j["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, j["nodes"][0]["scale"] = {2, 2, 2};
       },
       "nodes[0]", "has both a matrix and translation, rotation or scale"},
      {[](json& j) {
         j["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = {0.2, 0.2, 0.2};
       },
       "materials[0].pbrMetallicRoughness.baseColorFactor", "must hold 4 numbers, not 3"},
      {[](json& j) {
         j["materials"][0]["extensions"] = {{"KHR_materials_emissive_strength", {{"emissiveStrength", "4"}}}};
       },
       "materials[0].extensions.KHR_materials_emissive_strength.emissiveStrength", "must be a number, not \"4\""},
      {[](json& j) { j["asset"]["version"] = "1.0"; }, "asset.version", "'1.0' is not glTF 2.0 (2.x)"},
      {[](json& j) { j["asset"]["minVersion"] = "2.1"; }, "asset.minVersion", "this loader reads glTF 2.0"},
      {[](json& j) { j.erase("asset"); }, "", "has no asset"},
      {[](json& j) { j["scene"] = 5; }, "scene", "5 is not an index of scenes (1 defined)"},
      {[](json& j) { j["nodes"] = json::object(); }, "nodes", "must be an array, not {}"},
  };
  for (size_t k = 0; k < std::size(cases); ++k) {
    json j = base_gltf();
    cases[k].edit(j);
    SCOPED_TRACE(j.dump());
    expect_refused(test::write_file(dir / ("case" + std::to_string(k) + ".gltf"), j.dump()), cases[k].element,
                   cases[k].words);
  }
  // A quaternion 5e-4 longer than a unit one is let through and only rotates: 90 degrees about y
  // takes the corner (1, 0, 0) to (0, 0, -1), not scaled by 1.001.
  json j = base_gltf();
  const double s = std::sqrt(0.5) * 1.0005;
  j["nodes"][0]["rotation"] = {0, s, 0, s};
  const LoadResult r = load_scene(test::write_file(dir / "rotation.gltf", j.dump()));
  const Scene& sc = r.scene;
  const uint32_t v = sc.triangles[0].v[1];
  EXPECT_NEAR(sc.positions[v].x + sc.offset[0], 0.0, 1e-6);
  EXPECT_NEAR(sc.positions[v].z + sc.offset[2], -1.0, 1e-6);
}

// A buffer uri of "." made tinygltf allocate for a folder's size (std::bad_alloc); every buffer
// file that cannot be read whole, as its byteLength says, is refused naming the buffer, and so are
// uris that name no relative file.
TEST(GltfHostile, UnreadableBufferFilesAreRefusedNamingTheBuffer) {
  const fs::path dir = scene_dir("buffers");
  fs::create_directories(dir / "sub");
  test::write_file(dir / "short.bin", triangle_bytes().substr(0, 40));
  fs::create_symlink("/dev/zero", dir / "zero.bin");
  const std::pair<const char*, const char*> cases[] = {
      {".", "(uri '.') is a folder, not a file"},
      {"sub", "(uri 'sub') is a folder, not a file"},
      {"missing.bin", "(uri 'missing.bin') cannot open: No such file or directory"},
      {"short.bin", "(uri 'short.bin') holds 40 bytes, not its byteLength of 48"},
      {"zero.bin", "(uri 'zero.bin') holds more than its byteLength of 48 bytes"},
  };
  for (const auto& [uri, words] : cases)
    expect_refused(test::write_file(dir / "s.gltf", base_gltf(uri).dump()), "buffers[0]", words);
  expect_refused(test::write_file(dir / "s.gltf", base_gltf("tri%zz.bin").dump()), "buffers[0].uri",
                 "has a malformed percent escape");
  expect_refused(test::write_file(dir / "s.gltf", base_gltf("tri%00.bin").dump()), "buffers[0].uri",
                 "has a malformed percent escape");
  expect_refused(test::write_file(dir / "s.gltf", base_gltf("https://example.com/tri.bin").dump()), "buffers[0].uri",
                 "is not a relative reference to a file");
  expect_refused(test::write_file(dir / "s.gltf", base_gltf((dir / "tri.bin").string()).dump()), "buffers[0].uri",
                 "is an absolute path");
  json none = base_gltf();
  none["buffers"][0].erase("uri");
  expect_refused(test::write_file(dir / "s.gltf", none.dump()), "buffers[0]", "has no uri");
}

// Percent-encoded uris are read as RFC 3986 decodes them ('+' is a plus, not tinygltf's space, so
// "a+b.bin" is read and not a decoy "a b.bin"), and LoadResult::inputs holds the decoded path of
// every buffer and image file read.
TEST(GltfHostile, PercentEncodedFilesAreInputsAsDecoded) {
  const fs::path dir = scene_dir("uris");
  test::write_file(dir / "gltf uri space.bin", triangle_bytes());
  test::write_file(dir / "a+b.bin", triangle_bytes(1));
  test::write_file(dir / "a b.bin", triangle_bytes(8));  // the decoy
  const unsigned char rgb[6] = {0, 0, 0, 255, 255, 255};
  ASSERT_NE(stbi_write_png((dir / "tex ture.png").string().c_str(), 2, 1, 3, rgb, 6), 0);
  json j = base_gltf("gltf%20uri%20space.bin");
  j["images"] = {{{"uri", "tex%20ture.png"}}};
  j["textures"] = {{{"source", 0}}};
  j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
  const std::string path = test::write_file(dir / "s.gltf", j.dump());
  const LoadResult r = load_scene(path);
  std::set<fs::path> inputs;
  for (const std::string& in : r.inputs) inputs.insert(fs::weakly_canonical(in));
  EXPECT_EQ(inputs, (std::set<fs::path>{fs::weakly_canonical(path), fs::weakly_canonical(dir / "gltf uri space.bin"),
                                        fs::weakly_canonical(dir / "tex ture.png")}));
  EXPECT_EQ(r.scene.textures.size(), 1u);

  const LoadResult plus = load_scene(test::write_file(dir / "plus.gltf", base_gltf("a+b.bin").dump()));
  EXPECT_EQ(plus.scene.radius, load_scene(test::write_file(dir / "base.gltf", base_gltf().dump())).scene.radius);
  ASSERT_EQ(plus.inputs.size(), 2u);
  EXPECT_EQ(fs::weakly_canonical(plus.inputs[1]), fs::weakly_canonical(dir / "a+b.bin"));
}

// Through tpde-cl: --image naming the decoded buffer or image file of the scene is refused
// (exit 2) and the file is left as it was; nothing is written.
TEST(GltfHostile, OutputsNamingADecodedInputAreRefused) {
  const fs::path dir = scene_dir("cli");
  const std::string d = dir.string();
  test::write_file(dir / "gltf uri space", triangle_bytes());  // no extension: --image takes it as PNG
  const unsigned char rgb[6] = {0, 0, 0, 255, 255, 255};
  ASSERT_NE(stbi_write_png((dir / "tex ture.png").string().c_str(), 2, 1, 3, rgb, 6), 0);
  const std::string png = test::slurp(dir / "tex ture.png");
  json j = base_gltf("gltf%20uri%20space");
  j["images"] = {{{"uri", "tex%20ture.png"}}};
  j["textures"] = {{{"source", 0}}};
  j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
  test::write_file(dir / "s.gltf", j.dump());
  for (const char* input : {"gltf uri space", "tex ture.png"}) {
    const auto r = test::run_cli("--device cpu --photons 1000 " + d + "/s.gltf -o " + d + "/out.ply --image '" + d +
                                 "/" + input + "'");
    EXPECT_EQ(r.status, 2) << input << ": " << r.output;
    EXPECT_NE(r.output.find("is the input"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out.ply"));
  }
  EXPECT_TRUE(test::slurp(dir / "gltf uri space") == triangle_bytes()) << "the buffer was replaced";
  EXPECT_TRUE(test::slurp(dir / "tex ture.png") == png) << "the texture was replaced";
}
