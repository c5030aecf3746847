// Hostile results for `tpde-cl render` and tpde::read_result (issue 35): accessor sizes that wrap,
// PLY layouts the reader would misread, endless inputs, bad indices, geometry too small for float,
// and outputs that would replace a file the result names. Each is refused with the file's name
// (and header line), exit 1 (2 for an output path), and nothing written.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>

#include <tpde/tpde.h>

#include "output/ply_reader.h"
#include "test_util.h"

using namespace tpde;
namespace fs = std::filesystem;

namespace {

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < in.size(); i += 3) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16;
    if (i + 1 < in.size()) v |= uint32_t(uint8_t(in[i + 1])) << 8;
    if (i + 2 < in.size()) v |= uint32_t(uint8_t(in[i + 2]));
    out += k[v >> 18 & 63], out += k[v >> 12 & 63];
    out += i + 1 < in.size() ? k[v >> 6 & 63] : '=';
    out += i + 2 < in.size() ? k[v & 63] : '=';
  }
  return out;
}

// A one-triangle glTF result as write_gltf lays it out, with hooks to spoil any number in it.
struct Gltf {
  std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::string counts[5] = {"3", "3", "3", "3", "3"};  // POSITION, NORMAL, _IRRADIANCE, _RADIOSITY, indices
  std::string accessor_offset[5] = {"0", "0", "0", "0", "0"};
  std::string view_offset[5] = {"0", "36", "72", "108", "144"};
  std::string stride[5] = {"", "", "", "", ""};
  std::string view_of[5] = {"0", "1", "2", "3", "4"};
  std::string buffer_of = "0";
  std::string attribute[4] = {"0", "1", "2", "3"};
  std::string indices = "4";
  std::vector<uint32_t> idx = {0, 1, 2};
  std::string buffer_uri;  // an external file instead of a data: URI
  std::string images;      // the "images" array, if any

  std::string buffer() const {
    std::string b(156, '\0');
    const float n[9] = {0, 0, 1, 0, 0, 1, 0, 0, 1}, one[9] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
    std::memcpy(&b[0], pos.data(), 36);
    std::memcpy(&b[36], n, 36);
    std::memcpy(&b[72], one, 36);
    std::memcpy(&b[108], one, 36);
    std::memcpy(&b[144], idx.data(), 12);
    return b;
  }
  std::string json() const {
    const std::string uri =
        buffer_uri.empty() ? "data:application/octet-stream;base64," + base64(buffer()) : buffer_uri;
    std::string s =
        "{\"asset\":{\"version\":\"2.0\",\"extras\":{\"tpde_exposure\":1}},\"buffers\":[{\"byteLength\":156,\"uri\":"
        "\"" +
        uri + "\"}],\"bufferViews\":[";
    const int len[5] = {36, 36, 36, 36, 12};
    for (int i = 0; i < 5; ++i)
      s += std::string(i ? "," : "") + "{\"buffer\":" + buffer_of + ",\"byteOffset\":" + view_offset[i] +
           ",\"byteLength\":" + std::to_string(len[i]) + (stride[i].empty() ? "" : ",\"byteStride\":" + stride[i]) +
           "}";
    s += "],\"accessors\":[";
    for (int i = 0; i < 5; ++i)
      s += std::string(i ? "," : "") + "{\"bufferView\":" + view_of[i] + ",\"byteOffset\":" + accessor_offset[i] +
           ",\"componentType\":" + (i < 4 ? "5126" : "5125") + ",\"count\":" + counts[i] + ",\"type\":\"" +
           (i < 4 ? "VEC3" : "SCALAR") + "\"}";
    s += "],\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + attribute[0] +
         ",\"NORMAL\":" + attribute[1] + ",\"_IRRADIANCE\":" + attribute[2] + ",\"_RADIOSITY\":" + attribute[3] +
         "},\"indices\":" + indices + "}]}],\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}],\"scene\":0" +
         (images.empty() ? "" : ",\"images\":" + images) + "}";
    return s;
  }
};

const char* kPlyVertex =
    "property float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
    "property float irradiance_r\nproperty float irradiance_g\nproperty float irradiance_b\n"
    "property float radiosity_r\nproperty float radiosity_g\nproperty float radiosity_b\n";

// An ASCII result PLY of one triangle: `extra` goes after the header's format line, `face` is the face element.
std::string ply(const std::string& extra = "", const std::string& face = "3 0 1 2",
                const std::string& face_header = "element face 1\nproperty list uchar int vertex_indices\n") {
  return "ply\nformat ascii 1.0\n" + extra + "element vertex 3\n" + kPlyVertex + face_header + "end_header\n" +
         "0 0 0 0 0 1 1 1 1 1 1 1\n1 0 0 0 0 1 1 1 1 1 1 1\n0 1 0 0 0 1 1 1 1 1 1 1\n" + face + "\n";
}

// read_result's refusal of `path`: an InputError naming the file (and line `line` where > 0) whose
// message holds `says`; a crash, another exception or a result fails the test.
void expect_refused(const std::string& path, const std::string& says, long line = 0) {
  try {
    read_result(path);
    ADD_FAILURE() << path << ": read, expected a refusal (" << says << ")";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    if (line > 0) {
      EXPECT_EQ(e.line(), line) << e.what();
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << ": " << typeid(e).name() << ": " << e.what();
  }
}

// `tpde-cl render path` refused with exit 1, its message naming the file, and no image written.
void expect_render_refused(const fs::path& dir, const std::string& path, const std::string& says,
                           const std::string& prefix = "") {
  const fs::path png = dir / "out.png";
  const auto r = test::run_shell(prefix + "timeout 20 " + TPDE_CLI + " render " + path + " --image " + png.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("tpde-cl: " + path), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(says), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(png));
}

}  // namespace

// Item 1: a POSITION count whose (count - 1) * stride + 12 wraps passed the bounds check and wrote
// past a 2-float vector (SIGSEGV); every sum and product of an accessor's extent is now checked.
TEST(ResultHostile, AccessorSizesThatWrapAreRefused) {
  auto dir = test::scratch_dir("result-wrap");
  Gltf g;
  g.counts[0] = "6148914691236517206";
  const std::string path = test::write_file(dir / "wrap.gltf", g.json());
  expect_render_refused(dir, path, "POSITION");
  const std::string huge = "18446744073709551604";  // 2^64 - 12
  std::vector<std::pair<std::string, std::function<void(Gltf&)>>> cases = {
      {"NORMAL", [](Gltf& x) { x.counts[1] = "6148914691236517206"; }},
      {"_IRRADIANCE", [&](Gltf& x) { x.accessor_offset[2] = huge; }},
      {"_RADIOSITY", [&](Gltf& x) { x.view_offset[3] = huge; }},
      {"POSITION", [](Gltf& x) { x.stride[0] = "4"; }},                   // elements that overlap
      {"indices", [](Gltf& x) { x.counts[4] = "4611686018427387905"; }},  // count * 4 wraps to 4
      {"indices", [&](Gltf& x) { x.accessor_offset[4] = huge; }},
      {"indices", [](Gltf& x) { x.counts[4] = "4"; }},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    Gltf x;
    cases[i].second(x);
    expect_refused(test::write_file(dir / ("c" + std::to_string(i) + ".gltf"), x.json()), cases[i].first);
  }
}

// Item 2: a second vertex element was read into the same columns (a heap over-read and a garbage
// exposure, exit 0); every layout the reader would misread is refused with its header line.
TEST(ResultHostile, PlyLayoutsTheReaderWouldMisreadAreRefused) {
  auto dir = test::scratch_dir("result-layout");
  const std::string twice = test::write_file(
      dir / "twice.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\nelement vertex 1\nproperty float irradiance_r\n"
      "property float irradiance_g\nproperty float irradiance_b\nproperty float radiosity_r\nproperty float "
      "radiosity_g\n"
      "property float radiosity_b\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n5 5 5 5 5 5\n3 0 1 2\n");
  expect_render_refused(dir, twice, ":10: not a readable result PLY: a second element 'vertex'");
  expect_refused(twice, "a second element 'vertex'", 10);
  const std::vector<std::tuple<std::string, std::string, long>> cases = {
      {ply("", "3 0 1 2", "element face 1\nproperty list uchar float vertex_indices\n"), "not an integer type", 17},
      {ply("", "3 0 1 2 3 0 1 2",
           "element face 1\nproperty list uchar int vertex_indices\nproperty list uchar int vertex_index\n"),
       "the face element needs one vertex_indices list", 16},
      {ply("", "3 0 1 2 1",
           "element face 1\nproperty list uchar int vertex_indices\nproperty list uchar int texcoord\n"),
       "a face list other than vertex_indices", 18},
      {ply("", "3 0 1 2", "element face 1\nproperty list float int vertex_indices\n"), "count type", 17},
      {ply("", "", "element face 1\nproperty uchar flags\n"), "one vertex_indices list", 16},
      {ply("element stray 1\n"), "element 'stray' has no properties", 3},
      {ply("element stray 0\nproperty list uchar float junk\nproperty float junk\n"), "a second property 'junk'", 5},
      {ply("", "3 0 1 2",
           "element face 1\nproperty list uchar int vertex_indices\nelement vertex 1\nproperty float x\n"),
       "a second element 'vertex'", 18},
      {"ply\nformat binary_big_endian 1.0\nend_header\n", "binary_little_endian 1.0", 2},
      {"ply\nformat ascii 1.0\nelement vertex 3\nproperty list uchar float x\nend_header\n",
       "a list property in the vertex", 4},
      {"ply\nformat ascii 1.0\nelement vertex -1\nproperty float x\nend_header\n", "not a whole number", 3},
      {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float64x x\nend_header\n", "unknown type", 4},
      {"ply\nformat ascii 1.0\nvertex 3\nend_header\n", "an unknown header line", 3},
      {"ply\nformat ascii 1.0\nelement vertex 3\n", "no end_header", 3},
      {"ply\nformat ascii 1.0\nelement a 1000000000000\nproperty double x\nend_header\n", "more than the", 0},
      {"ply\nformat ascii 1.0\nelement a 9999999999999999999\nproperty double x\nproperty double y\nend_header\n",
       "larger than any file", 0},
  };
  for (size_t i = 0; i < cases.size(); ++i)
    expect_refused(test::write_file(dir / ("c" + std::to_string(i) + ".ply"), std::get<0>(cases[i])),
                   std::get<1>(cases[i]), std::get<2>(cases[i]));
  // Values that are not numbers a result holds, and a back side that is half there.
  expect_refused(test::write_file(dir / "nan.ply", ply().replace(ply().find("1 0 0 0 0 1 1"), 13, "1 0 0 0 0 1 nan")),
                 "not a finite number");
  expect_refused(test::write_file(dir / "frac.ply", ply("", "3 0 1.5 2")), "is not a int");
  expect_refused(test::write_file(dir / "neg.ply", ply("", "-1 0 1 2")), "is not a uchar");
  std::string half = ply();
  half.insert(half.find("element face"), "property float back_irradiance_r\nproperty float back_radiosity_r\n");
  half = half.substr(0, half.find("end_header\n") + 11) +
         "0 0 0 0 0 1 1 1 1 1 1 1 0 0\n1 0 0 0 0 1 1 1 1 1 1 1 0 0\n0 1 0 0 0 1 1 1 1 1 1 1 0 0\n3 0 1 2\n";
  expect_refused(test::write_file(dir / "half.ply", half), "not all six");
  std::string big = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n" + std::string(kPlyVertex) +
                    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  for (int v = 0; v < 3; ++v) {
    const float row[12] = {float(v == 1), float(v == 2), 0, 0, 0, 1, 1, v == 2 ? 1e30f * 1e30f : 1.f, 1, 1, 1, 1};
    big.append(reinterpret_cast<const char*>(row), sizeof row);
  }
  big += '\3';
  const int32_t f[3] = {0, 1, 2};
  big.append(reinterpret_cast<const char*>(f), sizeof f);
  expect_refused(test::write_file(dir / "inf.ply", big), "irradiance is not a finite float");
}

// Item 3: /dev/zero or an endless pipe as the result grew without bound (7.7 GB after 20 s); the
// PLY and glTF readers stop at the scene files' caps: 2 GiB a file, 1 MiB a line (16 MiB a header).
TEST(ResultHostile, EndlessInputsStopAtTheCaps) {
  auto dir = test::scratch_dir("result-endless");
  expect_render_refused(dir, "/dev/zero", "'ply'");
  expect_render_refused(dir, "/dev/stdin", "unknown header line", "yes ply | ");
  expect_render_refused(dir, "/dev/stdin", "a header line longer than 1048576", "(echo ply; yes | tr -d '\\n') | ");
  expect_render_refused(dir, "/dev/stdin", "a header longer than", "(echo ply; echo format ascii 1.0; yes comment) | ");
  expect_render_refused(
      dir, "/dev/stdin", "more than the 2147483648 bytes",
      "(printf 'ply\\nformat binary_little_endian 1.0\\nelement vertex 1000000000000\\nproperty float x\\n"
      "end_header\\n'; cat /dev/zero) | ");
  fs::create_symlink("/dev/zero", dir / "zero.glb");
  expect_render_refused(dir, (dir / "zero.glb").string(), "neither 'glTF' nor '{'");
  // A buffer that is a device (endless) is refused by name.
  fs::create_symlink("/dev/zero", dir / "zero.bin");
  Gltf g;
  g.buffer_uri = "zero.bin";
  expect_refused(test::write_file(dir / "dev.gltf", g.json()), "zero.bin");
  // The caps themselves, small: a file beyond max_bytes, a body line beyond max_line.
  const std::string long_file = test::write_file(dir / "long.ply", ply() + std::string(5000, ' '));
  try {
    read_ply(long_file, "PLY", TextLimits{4096, 1024});
    ADD_FAILURE() << "read beyond the cap";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(long_file + ": not a readable PLY: more than the 4096 bytes"),
              std::string::npos)
        << e.what();
  }
  const std::string long_line = test::write_file(dir / "line.ply", ply() + std::string(2000, ' ') + "\n");
  try {
    read_ply(long_line, "PLY", TextLimits{1 << 20, 1024});
    ADD_FAILURE() << "read a line beyond the cap";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a body line longer than 1024"), std::string::npos) << e.what();
  }
}

// Item 4: a bad attribute, view, buffer or vertex index gave vector::_M_range_check, or wrapped
// silently; every index is checked and refused with the file's name.
TEST(ResultHostile, BadIndicesNameTheFile) {
  auto dir = test::scratch_dir("result-index");
  Gltf bad_attr;
  bad_attr.attribute[1] = "99";
  const std::string attr = test::write_file(dir / "attr.gltf", bad_attr.json());
  expect_render_refused(dir, attr, "NORMAL (accessor 99): does not exist");
  std::vector<std::pair<std::string, std::function<void(Gltf&)>>> cases = {
      {"POSITION (accessor -5)", [](Gltf& x) { x.attribute[0] = "-5"; }},
      {"indices accessor out of bounds", [](Gltf& x) { x.indices = "42"; }},  // tinygltf's own check
      {"invalid bufferView", [](Gltf& x) { x.view_of[4] = "17"; }},
      {"missing buffer view", [](Gltf& x) { x.view_of[2] = "-1"; }},
      {"names vertex 7 of 3",
       [](Gltf& x) {
         x.idx = {0, 7, 2};
       }},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    Gltf x;
    cases[i].second(x);
    expect_refused(test::write_file(dir / ("c" + std::to_string(i) + ".gltf"), x.json()), cases[i].first);
  }
  expect_refused(test::write_file(dir / "face.ply", ply("", "3 0 9 2")), "face 0 names vertex 9 of 3");
  expect_refused(test::write_file(dir / "wide.ply", ply("", "3 0 4294967297 2",
                                                        "element face 1\nproperty list uchar uint vertex_indices\n")),
                 "is not a uint");
  expect_refused(test::write_file(dir / "wrap.ply", ply("", "3 0 4294967295 2",
                                                        "element face 1\nproperty list uchar uint vertex_indices\n")),
                 "names vertex 4294967295 of 3");
}

// Item 5: geometry spanning 1e-30 exited 2 blaming --camera, which was not given; the result is
// refused for what it is, as the scene loaders refuse such scenes.
TEST(ResultHostile, GeometryTooSmallForFloatNamesTheResult) {
  auto dir = test::scratch_dir("result-tiny");
  Gltf g;
  g.pos = {0, 0, 0, 1e-30f, 0, 0, 0, 1e-30f, 0};
  const std::string tiny = test::write_file(dir / "tiny.gltf", g.json());
  const fs::path png = dir / "out.png";
  const auto r = test::run_cli("render " + tiny + " --image " + png.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find(tiny + ": the result's vertices span less than 1e-18 units: too small for float arithmetic"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("--camera"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(png));
  // Small but within float arithmetic: rendered.
  g.pos = {0, 0, 0, 1e-12f, 0, 0, 0, 1e-12f, 0};
  const auto ok = test::run_cli("render -q " + test::write_file(dir / "small.gltf", g.json()) +
                                " --size 16x12 --image " + png.string());
  EXPECT_EQ(ok.status, 0) << ok.output;
}

// Item 6: --image could name the result's own buffer (only the .gltf was checked): every file the
// result names, percent-decoded as tinygltf reads it, is an input no output may replace.
TEST(ResultHostile, OutputsCannotReplaceFilesTheResultNames) {
  auto dir = test::scratch_dir("result-names");
  Gltf g;
  g.buffer_uri = "my%20data.png";
  test::write_file(dir / "my data.png", g.buffer());
  test::write_file(dir / "a tex.png", "not decoded");
  const std::string buffer_only = test::write_file(dir / "b.gltf", g.json());
  g.images = "[{\"uri\":\"a%20tex.png\"}]";
  const std::string path = test::write_file(dir / "r.gltf", g.json());
  for (const auto& [result, victim] : std::vector<std::pair<std::string, std::string>>{
           {buffer_only, "my data.png"}, {path, "my data.png"}, {path, "a tex.png"}}) {
    const std::string before = test::slurp(dir / victim);
    const auto r = test::run_cli("render " + result + " --image '" + (dir / victim).string() + "'");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("would be overwritten"), std::string::npos) << r.output;
    EXPECT_EQ(test::slurp(dir / victim), before) << victim;
  }
  const auto ok = test::run_cli("render -q " + path + " --size 16x12 --image " + (dir / "out.png").string());
  EXPECT_EQ(ok.status, 0) << ok.output;
}

// A PLY whose comments are cut short ("comment", "comment camera") threw std::out_of_range from
// substr; such comments are read as empty, the default camera used.
TEST(ResultHostile, ShortCommentsAreRead) {
  auto dir = test::scratch_dir("result-comments");
  const std::string path = test::write_file(dir / "c.ply", ply("comment\ncomment camera\ncomment exposure -3\n"));
  const auto r = test::run_cli("render -q " + path + " --size 16x12 --image " + (dir / "out.png").string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(read_result(path).exposure, 0.0);  // a negative exposure is not kept
}

// The result fuzzer's corpus (fuzz/corpus_result, where its crashes go as regression_*): each
// input, written as fuzz/fuzz_result.cpp writes it, reads as a finite result or is an InputError.
TEST(ResultHostile, FuzzCorpusReadsOrIsRefused) {
  auto dir = test::scratch_dir("result-corpus");
  size_t inputs = 0;
  for (const auto& entry : fs::directory_iterator(test::source_dir() + "/fuzz/corpus_result")) {
    const std::string bytes = test::slurp(entry.path());
    if (bytes.empty()) continue;
    static const char* ext[3] = {".ply", ".gltf", ".glb"};
    const std::string path = test::write_file(dir / ("r" + std::string(ext[uint8_t(bytes[0]) % 3])), bytes.substr(1));
    ++inputs;
    try {
      const SavedResult r = read_result(path);
      for (const auto& e : r.solution.irradiance)
        for (double x : e) EXPECT_TRUE(std::isfinite(x)) << entry.path();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << entry.path() << ": " << e.what();
    }
  }
  EXPECT_GE(inputs, 4u);
}
