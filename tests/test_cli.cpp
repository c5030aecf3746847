// The command-line tool as a user meets it: exit status 0/1/2, one-line errors naming file and
// line, no output file after a failure, nothing overwritten by a failed run, and a PLY whose
// header has the documented fields.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>

#include "testkit/ply_reader.h"
#include "testkit/scene_gen.h"
#include "test_util.h"

using namespace tpde;

namespace {

struct Outcome {
  int status;
  std::string output;  // stdout and stderr
};

Outcome run(const std::string& args) {
  std::string cmd = std::string(TPDE_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

}  // namespace

TEST(Cli, HelpAndVersion) {
  Outcome h = run("--help");
  EXPECT_EQ(h.status, 0);
  for (const char* opt : {"--device", "--photons", "--radius", "--seed", "--passes", "--max-edge", "--threads",
                          "--output", "--stats", "--ascii", "--list-devices", "--memory", "--version"})
    EXPECT_NE(h.output.find(opt), std::string::npos) << opt;
  Outcome v = run("--version");
  EXPECT_EQ(v.status, 0);
  EXPECT_NE(v.output.find("tpde-cl "), std::string::npos);
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run("").status, 2);
  EXPECT_EQ(run("--photons 0 x.obj").status, 2);
  EXPECT_EQ(run("--photons -5 x.obj").status, 2);
  EXPECT_EQ(run("--radius 0 x.obj").status, 2);
  EXPECT_EQ(run("--radius -1 x.obj").status, 2);
  EXPECT_EQ(run("--no-such-option x.obj").status, 2);
  EXPECT_EQ(run("--device gpu7 x.obj").status, 2);
}

TEST(Cli, BadInputExitsOneWithFileAndLineAndWritesNothing) {
  auto dir = test::scratch_dir("cli-bad");
  test::write_file(dir / "m.mtl", "newmtl lamp\nKd 0 0 0\nKe 1 1 1\n");
  std::string obj = test::write_file(dir / "bad.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl lamp\nf 1 2 9\n");
  auto out = dir / "out.ply";
  Outcome r = run("--device cpu " + obj + " -o " + out.string() + " --stats " + (dir / "s.json").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("bad.obj:6: vertex index 9 out of range"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(dir / "s.json"));
  Outcome missing = run("--device cpu " + (dir / "nope.obj").string() + " -o " + out.string());
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.output.find("nope.obj: no such file"), std::string::npos) << missing.output;
  // A failed run leaves an existing output untouched.
  test::write_file(out, "precious");
  EXPECT_EQ(run("--device cpu " + obj + " -o " + out.string()).status, 1);
  EXPECT_EQ(slurp(out), "precious");
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(Cli, WritesDocumentedPlyAndStats) {
  auto dir = test::scratch_dir("cli-ok");
  write_light_over_floor((dir / "lf.obj").string(), LightOverFloor{});
  auto ply = dir / "lf.ply", json = dir / "lf.json";
  Outcome r = run("--device cpu --photons 20000 " + (dir / "lf.obj").string() + " -o " + ply.string() + " --stats " +
              json.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const test::PlyFile p = test::read_ply(ply.string());
  EXPECT_EQ(p.format, "binary_little_endian");
  const test::PlyElement* v = p.element("vertex");
  const test::PlyElement* f = p.element("face");
  ASSERT_TRUE(v && f);
  const std::vector<std::string> props = {
      "x",           "y",           "z",           "nx",          "ny",          "nz",
      "irradiance_r", "irradiance_g", "irradiance_b", "radiosity_r", "radiosity_g", "radiosity_b",
      "back_irradiance_r", "back_irradiance_g", "back_irradiance_b", "back_radiosity_r", "back_radiosity_g",
      "back_radiosity_b", "red", "green", "blue"};
  ASSERT_EQ(v->properties.size(), props.size());
  for (size_t i = 0; i < props.size(); ++i) {
    EXPECT_EQ(v->properties[i].name, props[i]);
    EXPECT_EQ(v->properties[i].type, i < 18 ? "float" : "uchar") << props[i];
  }
  ASSERT_EQ(f->properties.size(), 1u);
  EXPECT_EQ(f->properties[0].name, "vertex_indices");
  EXPECT_EQ(f->properties[0].count_type, "uchar");
  EXPECT_EQ(f->properties[0].type, "int");
  // 17 x 17 floor vertices and the light's 4; the floor's 16 x 16 quads and the light, as triangles.
  EXPECT_EQ(v->count, 293u);
  EXPECT_EQ(p.faces.size(), 514u);
  for (const auto& face : p.faces) {
    ASSERT_EQ(face.size(), 3u);
    for (int64_t i : face) ASSERT_LT(size_t(i), v->count);
  }
  std::string s = slurp(json);
  for (const char* k : {"\"photons\"", "\"segments\"", "\"vertices\"", "\"bytes_per_segment\"", "\"trace_seconds\"",
                        "\"build_seconds\"", "\"estimate_seconds\"", "\"total_seconds\"", "\"candidates\"", "\"hits\"",
                        "\"device\""})
    EXPECT_NE(s.find(k), std::string::npos) << k;
  // ASCII output has the same header with the ascii format line.
  Outcome a = run("--device cpu --photons 20000 --ascii -q " + (dir / "lf.obj").string() + " -o " + (dir / "a.ply").string());
  ASSERT_EQ(a.status, 0) << a.output;
  const test::PlyFile pa = test::read_ply((dir / "a.ply").string());
  EXPECT_EQ(pa.format, "ascii");
  EXPECT_EQ(pa.vertex.at("irradiance_r").size(), 293u);
}

TEST(Cli, RendersAPngAndRejectsBadViewOptions) {
  auto dir = test::scratch_dir("cli-png");
  write_light_over_floor((dir / "lf.obj").string(), LightOverFloor{});
  const std::string base = "--device cpu --photons 20000 -q " + (dir / "lf.obj").string() + " -o " + (dir / "a.ply").string();
  auto png = dir / "a.png";
  Outcome r = run(base + " --image " + png.string() + " --size 64x48 --camera \"0,2,2;0,0,0;0,1,0;50\"");
  ASSERT_EQ(r.status, 0) << r.output;
  std::string p = slurp(png);
  ASSERT_GT(p.size(), 33u);
  EXPECT_EQ(p.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  // IHDR: width and height, big-endian, at bytes 16..23.
  auto be32 = [&](size_t o) { return (uint8_t(p[o]) << 24) | (uint8_t(p[o + 1]) << 16) | (uint8_t(p[o + 2]) << 8) | uint8_t(p[o + 3]); };
  EXPECT_EQ(be32(16), 64u);
  EXPECT_EQ(be32(20), 48u);
  EXPECT_EQ(run(base + " --image " + (dir / "b.png").string() + " --size 64by48").status, 2);
  EXPECT_EQ(run(base + " --image " + (dir / "b.png").string() + " --camera \"0,2,2;0,0,0;0,1,0\"").status, 2);
  EXPECT_EQ(run(base + " --image " + (dir / "b.png").string() + " --camera \"0,2,2;0,0,0;0,1,1;50\"").status, 2);  // up along the view
  EXPECT_FALSE(std::filesystem::exists(dir / "b.png"));
}

TEST(Cli, WarnsWhenEmittersFaceAwayAndWhenTheMtlIsMissing) {
  auto dir = test::scratch_dir("cli-warn");
  test::write_file(dir / "m.mtl", "newmtl lamp\nKd 0 0 0\nKe 1 1 1\nnewmtl w\nKd 0.5 0.5 0.5\n");
  // The light faces up (+y, counter-clockwise from above), away from the floor below it.
  std::string obj = test::write_file(dir / "away.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nusemtl w\nf 1 4 3 2\n"
                                                      "v 0 1 0\nv 1 1 0\nv 1 1 1\nv 0 1 1\nusemtl lamp\nf 5 8 7 6\n");
  Outcome r = run("--device cpu --photons 2000 -q " + obj + " -o " + (dir / "a.ply").string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("emitters face away"), std::string::npos) << r.output;
  // A missing MTL: a warning from the parser, then no emitter, so an error and no output.
  std::string nomtl = test::write_file(dir / "nomtl.obj", "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl lamp\nf 1 2 3\n");
  Outcome m = run("--device cpu -q " + nomtl + " -o " + (dir / "b.ply").string());
  EXPECT_EQ(m.status, 1);
  EXPECT_NE(m.output.find("gone.mtl"), std::string::npos) << m.output;
  EXPECT_NE(m.output.find("no emitter"), std::string::npos) << m.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "b.ply"));
  // A file name that is not UTF-8 loads like any other.
  std::string odd = (dir / "sc\xff\xfe.obj").string();
  std::filesystem::copy_file(obj, odd);
  EXPECT_EQ(run("--device cpu --photons 2000 -q '" + odd + "' -o " + (dir / "c.ply").string()).status, 0);
  // --memory: a budget too small is refused before any work; a tight one splits into passes.
  Outcome tiny = run("--device cpu -q --memory 1000 " + obj + " -o " + (dir / "d.ply").string());
  EXPECT_EQ(tiny.status, 1);
  EXPECT_NE(tiny.output.find("too small"), std::string::npos) << tiny.output;
  Outcome tight = run("--device cpu --photons 400000 --memory 90000000 " + obj + " -o " + (dir / "e.ply").string() +
                      " --stats " + (dir / "e.json").string());
  EXPECT_EQ(tight.status, 0) << tight.output;
  EXPECT_NE(slurp(dir / "e.json").find("\"memory_passes\": "), std::string::npos);
  EXPECT_EQ(slurp(dir / "e.json").find("\"memory_passes\": 1,"), std::string::npos) << "expected several passes";
}
