// The output formats, chosen by extension (issue 17): .ply, .glb, .gltf for -o; .png, .exr for
// --image; anything else a usage error before any work. Each file is read back with its own
// library (tinygltf, OpenEXR) and compared with the PLY and PNG of the same run.
#include <gtest/gtest.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <stb/stb_image.h>
#include <tiny_gltf.h>

#include <cstring>

#include <tpde/tpde.h>

#include "output/ply_reader.h"
#include "output/tonemap.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

TEST(Formats, UnknownExtensionsAreUsageErrors) {
  auto dir = test::scratch_dir("formats-ext");
  write_light_over_floor((dir / "lf.obj").string(), LightOverFloor{});
  const std::string obj = (dir / "lf.obj").string();
  for (const std::string& args : {"-o " + (dir / "out.obj").string(), "--image " + (dir / "a.jpg").string(),
                                  "-o " + (dir / "out.ply").string() + " --image " + (dir / "a.PNG.txt").string()}) {
    const auto r = test::run_cli("--device cpu --photons 1000 " + obj + " " + args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("unknown extension"), std::string::npos) << r.output;
  }
  // Refused before the scene is read: a missing scene is not what is reported.
  const auto r = test::run_cli((dir / "missing.obj").string() + " -o x.stl");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--output: unknown extension '.stl'"), std::string::npos) << r.output;
  size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 2u);  // lf.obj and lf.mtl only
  // Extensions are read case-insensitively.
  EXPECT_EQ(test::run_cli("--device cpu --photons 1000 -q " + obj + " -o " + (dir / "o.PLY").string()).status, 0);
}

namespace {

// Runs the light over a floor on the CPU with `args` in `dir`; returns the PLY it also writes.
PlyFile solve_with(const std::filesystem::path& dir, const std::string& args, bool floor_faces_down = false) {
  LightOverFloor p;
  p.floor_faces_down = floor_faces_down;
  write_light_over_floor((dir / "lf.obj").string(), p);
  const std::string base = "--device cpu --photons 20000 -q --seed 3 " + (dir / "lf.obj").string();
  const auto r = test::run_cli(base + " " + args);
  EXPECT_EQ(r.status, 0) << r.output;
  const auto ply = test::run_cli(base + " -o " + (dir / "same.ply").string());
  EXPECT_EQ(ply.status, 0) << ply.output;
  return read_ply((dir / "same.ply").string());
}

const float* floats(const tinygltf::Model& g, int accessor, size_t& count) {
  const tinygltf::Accessor& a = g.accessors.at(size_t(accessor));
  const tinygltf::BufferView& v = g.bufferViews.at(size_t(a.bufferView));
  EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  count = a.count;
  return reinterpret_cast<const float*>(g.buffers.at(size_t(v.buffer)).data.data() + v.byteOffset + a.byteOffset);
}

// The glTF file holds the PLY's vertices: positions (plus the node's translation), irradiance and
// radiosity as the same floats, and COLOR_0 the linear colour the PLY's sRGB bytes encode.
void expect_gltf_matches_ply(const tinygltf::Model& g, const PlyFile& ply, bool back) {
  ASSERT_EQ(g.meshes.size(), 1u);
  ASSERT_EQ(g.meshes[0].primitives.size(), 1u);
  const auto& attr = g.meshes[0].primitives[0].attributes;
  const size_t n = ply.vertex.at("x").size();
  size_t count = 0;
  const float* pos = floats(g, attr.at("POSITION"), count);
  ASSERT_EQ(count, n);
  const float* col = floats(g, attr.at("COLOR_0"), count);
  ASSERT_EQ(count, n);
  const float* irr = floats(g, attr.at("_IRRADIANCE"), count);
  ASSERT_EQ(count, n);
  const float* rad = floats(g, attr.at("_RADIOSITY"), count);
  ASSERT_EQ(count, n);
  EXPECT_EQ(attr.count("_BACK_IRRADIANCE") == 1, back);
  EXPECT_EQ(attr.count("_BACK_RADIOSITY") == 1, back);
  const float* birr = back ? floats(g, attr.at("_BACK_IRRADIANCE"), count) : nullptr;
  const float* err = floats(g, attr.at("_IRRADIANCE_STDERR"), count);
  ASSERT_EQ(count, n);
  EXPECT_EQ(attr.count("_BACK_IRRADIANCE_STDERR") == 1, back);
  const float* berr = back ? floats(g, attr.at("_BACK_IRRADIANCE_STDERR"), count) : nullptr;
  const std::vector<double>& t = g.nodes.at(0).translation;
  ASSERT_EQ(t.size(), 3u);
  const char* axes[3] = {"x", "y", "z"};
  const char* ch[3] = {"r", "g", "b"};
  const char* colour[3] = {"red", "green", "blue"};
  for (size_t v = 0; v < n; ++v)
    for (int c = 0; c < 3; ++c) {
      ASSERT_NEAR(pos[3 * v + c] + t[size_t(c)], ply.vertex.at(axes[c])[v], 1e-5) << v;
      ASSERT_EQ(irr[3 * v + c], float(ply.vertex.at(std::string("irradiance_") + ch[c])[v])) << v;
      ASSERT_EQ(rad[3 * v + c], float(ply.vertex.at(std::string("radiosity_") + ch[c])[v])) << v;
      ASSERT_EQ(err[3 * v + c], float(ply.vertex.at(std::string("irradiance_stderr_") + ch[c])[v])) << v;
      if (birr) {
        ASSERT_EQ(birr[3 * v + c], float(ply.vertex.at(std::string("back_irradiance_") + ch[c])[v])) << v;
        ASSERT_EQ(berr[3 * v + c], float(ply.vertex.at(std::string("back_irradiance_stderr_") + ch[c])[v])) << v;
      }
      ASSERT_GE(col[3 * v + c], 0.f);
      ASSERT_LE(col[3 * v + c], 1.f);
      ASSERT_NEAR(srgb8(col[3 * v + c]), ply.vertex.at(colour[c])[v], 1.0) << v;
    }
  EXPECT_EQ(g.accessors.at(size_t(g.meshes[0].primitives[0].indices)).count, 3 * ply.faces.size());
}

}  // namespace

TEST(Formats, GlbHoldsThePlysVertices) {
  auto dir = test::scratch_dir("formats-glb");
  const PlyFile ply = solve_with(dir, "-o " + (dir / "out.glb").string());
  const std::string bytes = test::slurp(dir / "out.glb");
  ASSERT_GE(bytes.size(), 12u);
  EXPECT_EQ(bytes.substr(0, 4), "glTF");
  tinygltf::Model g;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&g, &err, &warn, (dir / "out.glb").string())) << err;
  expect_gltf_matches_ply(g, ply, false);
  EXPECT_EQ(g.materials.at(0).extensions.count("KHR_materials_unlit"), 1u);
}

TEST(Formats, GltfTextHoldsThePlysVerticesAndBackSides) {
  auto dir = test::scratch_dir("formats-gltf");
  // The floor wound the wrong way: its vertices have a back side, which the file must carry.
  const PlyFile ply = solve_with(dir, "-o " + (dir / "out.gltf").string(), true);
  tinygltf::Model g;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadASCIIFromFile(&g, &err, &warn, (dir / "out.gltf").string())) << err;
  expect_gltf_matches_ply(g, ply, true);
}

// The EXR is the PNG before sRGB encoding: the same pixels, linear, with the same exposure.
TEST(Formats, ExrHasMagicSizeAndThePngsPixels) {
  auto dir = test::scratch_dir("formats-exr");
  write_cornell_box((dir / "cb.obj").string(), 100.0);
  const std::string base =
      "--device cpu --photons 20000 -q --size 40x30 " + (dir / "cb.obj").string() + " -o " + (dir / "cb.ply").string();
  for (const char* extra : {"", " --exr-float"}) {
    ASSERT_EQ(test::run_cli(base + " --image " + (dir / "a.exr").string() + extra).status, 0);
    ASSERT_EQ(test::run_cli(base + " --image " + (dir / "a.png").string()).status, 0);
    const std::string bytes = test::slurp(dir / "a.exr");
    ASSERT_GE(bytes.size(), 4u);
    EXPECT_EQ(bytes.substr(0, 4), std::string("\x76\x2f\x31\x01", 4));
    Imf::InputFile in((dir / "a.exr").string().c_str());
    const Imath::Box2i dw = in.header().dataWindow();
    ASSERT_EQ(dw.max.x - dw.min.x + 1, 40);
    ASSERT_EQ(dw.max.y - dw.min.y + 1, 30);
    for (const char* c : {"R", "G", "B"}) {
      ASSERT_NE(in.header().channels().findChannel(c), nullptr) << c;
      EXPECT_EQ(in.header().channels().findChannel(c)->type, *extra ? Imf::FLOAT : Imf::HALF);
    }
    std::vector<float> px(40 * 30 * 3);
    Imf::FrameBuffer fb;
    for (int c = 0; c < 3; ++c)
      fb.insert(std::string(1, "RGB"[c]), Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(px.data() + c),
                                                     3 * sizeof(float), 3 * sizeof(float) * 40));
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    int w = 0, h = 0, n = 0;
    unsigned char* png = stbi_load((dir / "a.png").string().c_str(), &w, &h, &n, 3);
    ASSERT_TRUE(png);
    ASSERT_EQ(w * h, 40 * 30);
    int lit = 0;
    for (size_t i = 0; i < px.size(); ++i) {
      EXPECT_NEAR(srgb8(px[i]), png[i], 1.0) << i;
      lit += px[i] > 0.01f;
    }
    EXPECT_GT(lit, 100);
    stbi_image_free(png);
  }
}
