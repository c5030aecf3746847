// The command-line tool as a user meets it: exit status 0/1/2, one-line errors naming file and
// line, no output file after a failure, nothing overwritten by a failed run, and a PLY whose
// header has the documented fields.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "output/ply_reader.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {
using Outcome = test::CliOutcome;
Outcome run(const std::string& args) { return test::run_cli(args); }
std::string slurp(const std::filesystem::path& p) { return test::slurp(p); }
}  // namespace

TEST(Cli, HelpAndVersion) {
  Outcome h = run("--help");
  EXPECT_EQ(h.status, 0);
  for (const char* opt : {"--device", "--photons", "--radius", "--seed", "--passes", "--max-edge", "--threads",
                          "--output", "--stats", "--ascii", "--list-devices", "--memory", "--version"})
    EXPECT_NE(h.output.find(opt), std::string::npos) << opt;
  // In README's groups: every option under one of them, none left in the catch-all but help and version.
  for (const char* group : {"Photons and the estimate:", "Mesh:", "Light:", "Outputs:", "Device and memory:",
                            "The paper's estimator and its corrections:", "Tuning:"})
    EXPECT_NE(h.output.find(group), std::string::npos) << group;
  const size_t other = h.output.find("\nOptions:\n"), next = h.output.find(":\n", other + 10);
  ASSERT_NE(other, std::string::npos);
  const std::string catch_all = h.output.substr(other, next - other);
  EXPECT_EQ(catch_all.find("--photons"), std::string::npos) << catch_all;
  size_t dashes = 0;
  for (size_t at = catch_all.find("  --"); at != std::string::npos; at = catch_all.find("  --", at + 4)) ++dashes;
  EXPECT_EQ(dashes, 1u) << "help (-h,--help) and version only: " << catch_all;
  EXPECT_NE(catch_all.find("--version"), std::string::npos) << catch_all;
  Outcome v = run("--version");
  EXPECT_EQ(v.status, 0);
  EXPECT_NE(v.output.find("tpde-cl "), std::string::npos);
}

namespace {

// A line's width as a terminal shows it: UTF-8 continuation bytes take no column.
size_t columns(const std::string& line) {
  size_t n = 0;
  for (const char c : line) n += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  return n;
}

// The long options a --help lists: those that start its option lines ("  -o,--output FILE ...").
std::set<std::string> listed_options(const std::string& help) {
  std::set<std::string> names;
  std::istringstream in(help);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("  -", 0) != 0) continue;
    const size_t at = line.find("--");
    if (at != std::string::npos) names.insert(line.substr(at, line.find_first_of(" =", at) - at));
  }
  return names;
}

// The long options docs/reference.md's option tables give, --help and --version among them.
std::set<std::string> documented_options() {
  const std::string doc = slurp(test::source_dir() + "/docs/reference.md");
  const size_t from = doc.find("## Options, formats and exit status"), to = doc.find("\n## ", from);
  std::set<std::string> names;
  std::istringstream in(doc.substr(from, to - from));
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("| `", 0) != 0) continue;
    const std::string cell = line.substr(0, line.find('|', 1));
    for (size_t at = cell.find("--"); at != std::string::npos; at = cell.find("--", at + 2)) {
      const size_t end = cell.find_first_not_of("abcdefghijklmnopqrstuvwxyz-", at + 2);
      names.insert(cell.substr(at, end - at));
    }
  }
  return names;
}

}  // namespace

// Issue 37: --help reads as a user reads it: wrapped to the width (COLUMNS where stdout is no
// terminal, held to 60 at least), every value with its type rather than CLI11's generic TEXT and
// its default, and every option listed (the solve's: every one docs/reference.md gives).
TEST(Cli, HelpWrapsToTheWidthAndShowsEveryType) {
  std::string solve_help, render_help;
  for (const int width : {80, 120, 20})
    for (const char* command : {"--help", "render --help"}) {
      const Outcome h = test::run_shell("COLUMNS=" + std::to_string(width) + " " + TPDE_CLI + " " + command);
      ASSERT_EQ(h.status, 0) << command << ": " << h.output;
      const size_t limit = size_t(std::max(width, 60));
      size_t widest = 0;
      std::string too_long;
      std::istringstream in(h.output);
      for (std::string line; std::getline(in, line);) {
        if (columns(line) > limit) too_long += line + "\n";
        widest = std::max(widest, columns(line));
      }
      EXPECT_EQ(too_long, "") << command << " at COLUMNS=" << width;
      // The width followed, not one fixed below it.
      if (width == 120) {
        EXPECT_GT(widest, 80u) << command;
      }
      EXPECT_EQ(h.output.find(" TEXT"), std::string::npos) << command << ":\n" << h.output;
      if (width == 80) (command[0] == '-' ? solve_help : render_help) = h.output;
    }
  EXPECT_EQ(listed_options(solve_help), documented_options()) << solve_help;
  EXPECT_EQ(listed_options(render_help), (std::set<std::string>{"--help", "--image", "--exr-float", "--camera",
                                                                "--size", "--image-quantity", "--exposure", "--quiet"}))
      << render_help;
  for (const char* shown : {"  scene FILE", "  --photons COUNT=1000000", "  --memory BYTES", "  --size WxH=640x480",
                            "  --crease-angle DEGREES=30", "  --sun X,Y,Z:R,G,B", "  --emit NAME=R,G,B",
                            "  --estimator {tpde,photonmap}=tpde"})
    EXPECT_NE(solve_help.find(shown), std::string::npos) << shown << "\n" << solve_help;
  for (const char* shown : {"  result FILE REQUIRED", "  --image FILE REQUIRED", "  --size WxH=640x480"})
    EXPECT_NE(render_help.find(shown), std::string::npos) << shown << "\n" << render_help;
}

// Issue 17: counts in scientific notation are read when whole; a misspelt option names the one
// it meant; tinyobjloader's repeated warning comes once with its count.
TEST(Cli, CountsInScientificNotationAndSuggestions) {
  auto dir = test::scratch_dir("cli-sci");
  write_light_over_floor((dir / "lf.obj").string(), LightOverFloor{});
  const auto ok = run("--device cpu --photons 2e3 --stats " + (dir / "s.json").string() + " -q " +
                      (dir / "lf.obj").string() + " -o " + (dir / "lf.ply").string());
  ASSERT_EQ(ok.status, 0) << ok.output;
  EXPECT_NE(slurp(dir / "s.json").find("\"photons\": 2000,"), std::string::npos);
  // Decimal suffixes, as --memory takes units: 2.5k is 2,500; a count that is not whole is refused.
  const auto k = run("--device cpu --photons 2.5k --stats " + (dir / "k.json").string() + " -q " +
                     (dir / "lf.obj").string() + " -o " + (dir / "k.ply").string());
  ASSERT_EQ(k.status, 0) << k.output;
  EXPECT_NE(slurp(dir / "k.json").find("\"photons\": 2500,"), std::string::npos);
  // Every count takes them (the signed ones too), within its own range.
  const auto tile = run("--device cpu --photons 2k --tile-size 1k --stats " + (dir / "t.json").string() + " -q " +
                        (dir / "lf.obj").string() + " -o " + (dir / "t.ply").string());
  ASSERT_EQ(tile.status, 0) << tile.output;
  const auto tiles = run("--tile-size 5k x.obj");
  EXPECT_EQ(tiles.status, 2);
  EXPECT_NE(tiles.output.find("--tile-size: "), std::string::npos) << tiles.output;
  const auto part = run("--photons 1.0001k x.obj");
  EXPECT_EQ(part.status, 2);
  EXPECT_NE(part.output.find("--photons: must be a whole number"), std::string::npos) << part.output;
  const auto one_dash = run("-photons 1000 x.obj");
  EXPECT_EQ(one_dash.status, 2);
  EXPECT_NE(one_dash.output.find("unknown option '-photons' (did you mean --photons?)"), std::string::npos)
      << one_dash.output;
  const auto typo = run("--phtons 5 x.obj");
  EXPECT_EQ(typo.status, 2);
  EXPECT_NE(typo.output.find("unknown option '--phtons' (did you mean --photons?)"), std::string::npos) << typo.output;
  const auto far = run("--zzzzzzzz x.obj");
  EXPECT_EQ(far.status, 2);
  EXPECT_NE(far.output.find("unknown option '--zzzzzzzz'"), std::string::npos) << far.output;
  // Three materials with both d and Tr: one warning.
  test::write_file(dir / "dt.mtl",
                   "newmtl a\nKd 0.5\nd 1\nTr 0\nnewmtl b\nKd 0.5\nd 1\nTr 0\n"
                   "newmtl lamp\nKe 1\nd 1\nTr 0\n");
  test::write_file(dir / "dt.obj",
                   "mtllib dt.mtl\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 1 0\nusemtl a\nf 1 3 2\n"
                   "usemtl b\nf 1 2 4\nusemtl lamp\nf 1 4 3\n");
  const auto dt = run("--device cpu --photons 1000 " + (dir / "dt.obj").string() + " -o " + (dir / "dt.ply").string());
  EXPECT_EQ(dt.status, 0) << dt.output;
  EXPECT_NE(dt.output.find("3 materials define both `d` and `Tr`; `d` is used (a, b, lamp)"), std::string::npos)
      << dt.output;
  EXPECT_EQ(dt.output.find("Both `d`"), std::string::npos) << dt.output;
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

// Every numeric option is finite and in range or a usage error that names the flag and says the
// range in words, before any file is read (x.obj does not exist). Each of these once slipped
// through: nan passed CLI11's range checks, 1e39 and 1e-50 became inf and 0 as floats (0 is the
// default radius), 2^64 wrapped to 2^64 - 1 (and 0 photons were traced), sscanf wrapped device
// numbers, and CLI11 printed 309-digit bounds.
TEST(Cli, EveryNumericOptionIsCheckedAndSaysItsRange) {
  const std::pair<const char*, const char*> cases[] = {
      {"--crease-angle nan", "from 0 to 180 degrees"},
      {"--crease-angle 181", "from 0 to 180 degrees"},
      {"--radius nan", "from 1e-18 to 1e18"},
      {"--radius inf", "from 1e-18 to 1e18"},
      {"--radius 1e39", "from 1e-18 to 1e18"},
      {"--radius 1e-50", "from 1e-18 to 1e18"},
      {"--radius 1e400", "from 1e-18 to 1e18"},
      {"--max-edge 1e-50", "from 1e-18 to 1e18"},
      {"--max-edge nan", "from 1e-18 to 1e18"},
      {"--passes 0", "from 1 to the number of photons"},
      {"--passes 11 --photons 10", "from 1 to the number of photons"},
      {"--photons 18446744073709551616", "from 1 to 18446744073709551615"},
      {"--photons 1.5e0", "from 1 to 18446744073709551615"},
      {"--photons 1e20", "from 1 to 18446744073709551615"},
      {"--photons -1", "from 1 to 18446744073709551615"},
      {"--seed -1", "from 0 to 18446744073709551615"},
      {"--seed 18446744073709551616", "from 0 to 18446744073709551615"},
      {"--max-bounces 0", "from 1 to 18446744073709551615"},
      {"--max-bounces 18446744073709551616", "from 1 to 18446744073709551615"},
      {"--patches 0", "from 1 to 64"},
      {"--patches 65", "from 1 to 64"},
      {"--slabs 1e3", "from 1 to 64"},
      {"--tile-size nan", "from 1 to 4096"},
      {"--tile-size 0", "from 1 to 4096"},
      {"--threads 0", "from 1 to 4096"},
      {"--sun-diameter nan", "from 0 to 90"},  // without --sun too: a value that means nothing is refused
      {"--sun-diameter banana", "from 0 to 90"},
      {"--sun-diameter 91", "from 0 to 90"},
      {"--emit light=1e-40", "between 1.2e-38 and 1e38"},  // as MTL's Ke is
      {"--threads 99999999999", "from 1 to 4096"},
      {"--memory -5", "number of bytes"},
      {"--memory 1.5", "number of bytes"},
      {"--memory 3Q", "with a unit"},
      {"--memory -1K", "with a unit"},
      {"--memory nanG", "with a unit"},
      {"--memory 99999999T", "with a unit"},
      {"--memory 0.5B", "with a unit"},
      {"--memory 1.5B", "with a unit"},
      {"--memory 1e-20G", "with a unit"},
      {"--memory 1gb", "with a unit"},
      {"--exposure nan", "from 1e-30 to 1e30"},
      {"--exposure 0", "from 1e-30 to 1e30"},
      {"--size 99999999999x5", "from 1 to 16384"},
      {"--size 5x", "from 1 to 16384"},
      {"--device opencl:1", "opencl:P:D"},
      {"--device opencl:0:0:1", "opencl:P:D"},
      {"--device opencl:-1:0", "opencl:P:D"},
      {"--device opencl:99999999999:0", "opencl:P:D"},
      {"--camera \"0,0,1;0,0,0;0,1,0;nan\"", "field of view"},
      {"--target-error nan", "from 1e-6 to 1"},
      {"--target-error 0", "from 1e-6 to 1"},
      {"--target-error 1.5", "from 1e-6 to 1"},
      {"--target-error -0.01", "from 1e-6 to 1"},
      {"--time-limit inf", "from 0.001 to 1e9"},
      {"--time-limit 0", "from 0.001 to 1e9"},
      {"--time-limit 1e-9", "from 0.001 to 1e9"},
  };
  for (const auto& [args, words] : cases) {
    const Outcome r = run(std::string("-q ") + args + " x.obj");
    EXPECT_EQ(r.status, 2) << args << ": " << r.output;
    const std::string flag = std::string(args).substr(0, std::string(args).find(' '));
    EXPECT_NE(r.output.find("tpde-cl: " + flag + ": "), std::string::npos) << args << ": " << r.output;
    EXPECT_NE(r.output.find(words), std::string::npos) << args << ": " << r.output;
    EXPECT_LT(r.output.size(), 300u) << args << ": " << r.output;
  }
}

TEST(Cli, BadInputExitsOneWithFileAndLineAndWritesNothing) {
  auto dir = test::scratch_dir("cli-bad");
  test::write_file(dir / "m.mtl", "newmtl lamp\nKd 0 0 0\nKe 1 1 1\n");
  std::string obj =
      test::write_file(dir / "bad.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl lamp\nf 1 2 9\n");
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
  // The mesh as loaded (--refine none), so that its counts are known; the default refinement has
  // tests of its own (test_refine.cpp).
  Outcome r = run("--device cpu --photons 20000 --refine none " + (dir / "lf.obj").string() + " -o " + ply.string() +
                  " --stats " + json.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const PlyFile p = read_ply(ply.string());
  EXPECT_EQ(p.format, "binary_little_endian");
  const PlyElement* v = p.element("vertex");
  const PlyElement* f = p.element("face");
  ASSERT_TRUE(v && f);
  const std::vector<std::string> props = {"x",
                                          "y",
                                          "z",
                                          "nx",
                                          "ny",
                                          "nz",
                                          "irradiance_r",
                                          "irradiance_g",
                                          "irradiance_b",
                                          "radiosity_r",
                                          "radiosity_g",
                                          "radiosity_b",
                                          "back_irradiance_r",
                                          "back_irradiance_g",
                                          "back_irradiance_b",
                                          "back_radiosity_r",
                                          "back_radiosity_g",
                                          "back_radiosity_b",
                                          "irradiance_stderr_r",
                                          "irradiance_stderr_g",
                                          "irradiance_stderr_b",
                                          "back_irradiance_stderr_r",
                                          "back_irradiance_stderr_g",
                                          "back_irradiance_stderr_b",
                                          "irradiance_bias_r",
                                          "irradiance_bias_g",
                                          "irradiance_bias_b",
                                          "back_irradiance_bias_r",
                                          "back_irradiance_bias_g",
                                          "back_irradiance_bias_b",
                                          "disc_radius",
                                          "red",
                                          "green",
                                          "blue"};
  ASSERT_EQ(v->properties.size(), props.size());
  for (size_t i = 0; i < props.size(); ++i) {
    EXPECT_EQ(v->properties[i].name, props[i]);
    EXPECT_EQ(v->properties[i].type, i < 31 ? "float" : "uchar") << props[i];
  }
  // Each vertex's radius from the pilot, within the documented bounds around the sphere rule's.
  LoadResult lr = load_obj((dir / "lf.obj").string());
  const double r0 = default_radius(lr.scene, 20000);
  for (size_t i = 0; i < v->count; ++i) {
    EXPECT_GE(p.vertex.at("disc_radius")[i], 0.25 * r0 * (1 - 1e-6));
    EXPECT_LE(p.vertex.at("disc_radius")[i], 5 * r0 * (1 + 1e-6));
  }
  // Lit floor vertices carry a standard error below their irradiance; the summary reports them.
  for (size_t i = 0; i < v->count; ++i)
    if (p.vertex.at("irradiance_r")[i] > 0) {
      EXPECT_GT(p.vertex.at("irradiance_stderr_r")[i], 0.0);
      EXPECT_LT(p.vertex.at("irradiance_stderr_r")[i], p.vertex.at("irradiance_r")[i]);
    }
  EXPECT_NE(r.output.find("relative error over "), std::string::npos) << r.output;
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
  for (const char* k : {"\"photons\"",
                        "\"segments\"",
                        "\"vertices\"",
                        "\"bytes_per_segment\"",
                        "\"trace_seconds\"",
                        "\"build_seconds\"",
                        "\"estimate_seconds\"",
                        "\"total_seconds\"",
                        "\"candidates\"",
                        "\"hits\"",
                        "\"device\"",
                        "\"relative_error\"",
                        "\"p90\"",
                        "\"fitted_vertices\"",
                        "\"refine_rounds\"",
                        "\"refined_vertices\"",
                        "\"radius_min\"",
                        "\"radius_max\"",
                        "\"radius_seconds\"",
                        "\"reflectance_seconds\""})
    EXPECT_NE(s.find(k), std::string::npos) << k;
  // ASCII output has the same header with the ascii format line.
  Outcome a = run("--device cpu --photons 20000 --refine none --ascii -q " + (dir / "lf.obj").string() + " -o " +
                  (dir / "a.ply").string());
  ASSERT_EQ(a.status, 0) << a.output;
  const PlyFile pa = read_ply((dir / "a.ply").string());
  EXPECT_EQ(pa.format, "ascii");
  EXPECT_EQ(pa.vertex.at("irradiance_r").size(), 293u);
}

TEST(Cli, RendersAPngAndRejectsBadViewOptions) {
  auto dir = test::scratch_dir("cli-png");
  write_light_over_floor((dir / "lf.obj").string(), LightOverFloor{});
  const std::string base =
      "--device cpu --photons 20000 -q " + (dir / "lf.obj").string() + " -o " + (dir / "a.ply").string();
  auto png = dir / "a.png";
  Outcome r = run(base + " --image " + png.string() + " --size 64x48 --camera \"0,2,2;0,0,0;0,1,0;50\"");
  ASSERT_EQ(r.status, 0) << r.output;
  std::string p = slurp(png);
  ASSERT_GT(p.size(), 33u);
  EXPECT_EQ(p.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  // IHDR: width and height, big-endian, at bytes 16..23.
  auto be32 = [&](size_t o) {
    return (uint8_t(p[o]) << 24) | (uint8_t(p[o + 1]) << 16) | (uint8_t(p[o + 2]) << 8) | uint8_t(p[o + 3]);
  };
  EXPECT_EQ(be32(16), 64u);
  EXPECT_EQ(be32(20), 48u);
  EXPECT_EQ(run(base + " --image " + (dir / "b.png").string() + " --size 64by48").status, 2);
  EXPECT_EQ(run(base + " --image " + (dir / "b.png").string() + " --camera \"0,2,2;0,0,0;0,1,0\"").status, 2);
  EXPECT_EQ(run(base + " --image " + (dir / "b.png").string() + " --camera \"0,2,2;0,0,0;0,1,1;50\"").status,
            2);  // up along the view
  EXPECT_FALSE(std::filesystem::exists(dir / "b.png"));
}

TEST(Cli, WarnsWhenEmittersFaceAwayAndWhenTheMtlIsMissing) {
  auto dir = test::scratch_dir("cli-warn");
  test::write_file(dir / "m.mtl", "newmtl lamp\nKd 0 0 0\nKe 1 1 1\nnewmtl w\nKd 0.5 0.5 0.5\n");
  // The light faces up (+y, counter-clockwise from above), away from the floor below it.
  std::string obj = test::write_file(dir / "away.obj",
                                     "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nusemtl w\nf 1 4 3 2\n"
                                     "v 0 1 0\nv 1 1 0\nv 1 1 1\nv 0 1 1\nusemtl lamp\nf 5 8 7 6\n");
  Outcome r = run("--device cpu --photons 2000 -q " + obj + " -o " + (dir / "a.ply").string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("emitters face away"), std::string::npos) << r.output;
  // A missing MTL: a warning from the parser, then no emitter, so an error and no output.
  std::string nomtl =
      test::write_file(dir / "nomtl.obj", "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl lamp\nf 1 2 3\n");
  Outcome m = run("--device cpu -q " + nomtl + " -o " + (dir / "b.ply").string());
  EXPECT_EQ(m.status, 1);
  EXPECT_NE(m.output.find("gone.mtl"), std::string::npos) << m.output;
  EXPECT_NE(m.output.find("no emitter"), std::string::npos) << m.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "b.ply"));
  // A file name that is not UTF-8 loads like any other.
  std::string odd = (dir / "sc\xff\xfe.obj").string();
  std::filesystem::copy_file(obj, odd);
  EXPECT_EQ(run("--device cpu --photons 2000 -q '" + odd + "' -o " + (dir / "c.ply").string()).status, 0);
}

// In the Memory suite, which the sanitizer run leaves out: under ASan the resident memory is mostly
// its shadow and allocator, so a tight budget cannot hold there.
TEST(Memory, CliRefusesATinyBudgetAndSplitsATightOneIntoPasses) {
  auto dir = test::scratch_dir("cli-memory");
  test::write_file(dir / "m.mtl", "newmtl lamp\nKd 0 0 0\nKe 1 1 1\nnewmtl w\nKd 0.5 0.5 0.5\n");
  std::string obj = test::write_file(dir / "away.obj",
                                     "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nusemtl w\nf 1 4 3 2\n"
                                     "v 0 1 0\nv 1 1 0\nv 1 1 1\nv 0 1 1\nusemtl lamp\nf 5 8 7 6\n");
  // --memory: a budget too small is refused before any work; a tight one splits into passes.
  Outcome tiny = run("--device cpu -q --memory 1000 " + obj + " -o " + (dir / "d.ply").string());
  EXPECT_EQ(tiny.status, 1);
  EXPECT_NE(tiny.output.find("too small"), std::string::npos) << tiny.output;
  // Units: K is 1024 bytes, kB 1000 (the refusal quotes the budget in MB); 2.01kB is 2,010 bytes,
  // though its double product falls just short of it (2,009 when floored).
  for (const auto& [budget, quoted] :
       {std::pair{"1.5K", "0.001536"}, std::pair{"2kB", "0.002"}, std::pair{"2.01kB", "0.00201"}}) {
    Outcome u = run(std::string("--device cpu -q --memory ") + budget + " " + obj + " -o " + (dir / "d.ply").string());
    EXPECT_EQ(u.status, 1) << budget;
    EXPECT_NE(u.output.find(std::string("budget of ") + quoted + " MB is too small"), std::string::npos) << u.output;
  }
  Outcome tight = run("--device cpu --photons 400000 --memory 45000000 " + obj + " -o " + (dir / "e.ply").string() +
                      " --stats " + (dir / "e.json").string());
  EXPECT_EQ(tight.status, 0) << tight.output;
  EXPECT_NE(slurp(dir / "e.json").find("\"memory_passes\": "), std::string::npos);
  EXPECT_EQ(slurp(dir / "e.json").find("\"memory_passes\": 1,"), std::string::npos) << "expected several passes";
}

namespace {

// A closed grey box (side 2) lit by a square lamp facing +z; `poke` moves the lamp so that half of
// it lies outside the wall x = 1.
std::string lamp_in_box(const std::filesystem::path& dir, bool poke) {
  ObjBuilder b;
  b.material("grey", {0.5, 0.5, 0.5});
  b.material("lamp", {0, 0, 0}, {1, 1, 1});
  const P3 c[8] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, {-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}};
  const int f[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {3, 2, 6, 7}, {0, 3, 7, 4}, {1, 2, 6, 5}};
  b.group("box", "grey");
  for (const auto& q : f) b.quad_facing(c[q[0]], c[q[1]], c[q[2]], c[q[3]], 4, 4, {0, 0, 0});
  const double x0 = poke ? 0.6 : -0.4, x1 = x0 + 0.8;
  b.group("lamp", "lamp");
  b.quad_facing({x0, -0.4, -0.5}, {x1, -0.4, -0.5}, {x1, 0.4, -0.5}, {x0, 0.4, -0.5}, 1, 1, {0, 0, 1});
  const std::string path = (dir / (poke ? "poke.obj" : "closed.obj")).string();
  b.write(path);
  return path;
}

double json_number(const std::string& json, const std::string& key) {
  const size_t at = json.find("\"" + key + "\": ");
  return at == std::string::npos ? -1 : std::stod(json.substr(at + key.size() + 4));
}

}  // namespace

// A leak is light of the scene's own emitters leaving a scene that looks closed from its centre:
// the warning gives the figure the statistics hold; a closed box and the open Cornell box do not
// warn (the latter is open: its front is missing, as published).
TEST(Cli, WarnsAboutALeakWithItsFigure) {
  auto dir = test::scratch_dir("cli-leak");
  Outcome poke = run("--device cpu --photons 50000 -q " + lamp_in_box(dir, true) + " -o " + (dir / "p.ply").string() +
                     " --stats " + (dir / "p.json").string());
  ASSERT_EQ(poke.status, 0) << poke.output;
  const std::string js = slurp(dir / "p.json");
  const double leak = json_number(js, "local_escaped_segments") / json_number(js, "local_segments");
  EXPECT_GT(leak, 0.1);
  EXPECT_EQ(json_number(js, "open_fraction"), 0.0);
  char figure[32];
  std::snprintf(figure, sizeof figure, "%.1f%% of the photon segments", 100 * leak);
  EXPECT_NE(poke.output.find(figure), std::string::npos) << figure << "\n" << poke.output;
  Outcome closed =
      run("--device cpu --photons 50000 -q " + lamp_in_box(dir, false) + " -o " + (dir / "c.ply").string());
  ASSERT_EQ(closed.status, 0) << closed.output;
  EXPECT_EQ(closed.output.find("leave it"), std::string::npos) << closed.output;
  Outcome cb = run("--device cpu --photons 50000 -q " + test::source_dir() + "/scenes/cornell-box.obj -o " +
                   (dir / "cb.ply").string() + " --stats " + (dir / "cb.json").string());
  ASSERT_EQ(cb.status, 0) << cb.output;
  EXPECT_EQ(cb.output.find("leave it"), std::string::npos) << cb.output;
  EXPECT_GT(json_number(slurp(dir / "cb.json"), "open_fraction"), 0.05);
}

// An open scene whose bounding box's centre lies on a face (a card standing on a floor) looks
// open from its centre, not closed: the probe rays go on past that face, and no leak is claimed.
TEST(Cli, AFaceThroughTheCentreLeavesAnOpenSceneOpen) {
  auto dir = test::scratch_dir("cli-card");
  test::write_file(dir / "card.mtl", "newmtl grey\nKd 0.5 0.5 0.5\nnewmtl lamp\nKd 0 0 0\nKe 5 5 5\n");
  test::write_file(dir / "card.obj",
                   "mtllib card.mtl\n"
                   "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\n"        // floor, facing +y
                   "v 0 0 -0.5\nv 0 0 0.5\nv 0 1 0.5\nv 0 1 -0.5\n"  // card in x = 0: the centre (0, 0.5, 0)
                   "v 0.25 1 -0.25\nv 0.75 1 -0.25\nv 0.75 1 0.25\nv 0.25 1 0.25\n"  // lamp, facing -y
                   "usemtl grey\nf 1 4 3 2\nf 5 6 7 8\nusemtl lamp\nf 9 10 11 12\n");
  Outcome r = run("--device cpu --photons 50000 -q " + (dir / "card.obj").string() + " -o " + (dir / "c.ply").string() +
                  " --stats " + (dir / "c.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_GT(json_number(slurp(dir / "c.json"), "open_fraction"), 0.3);
  EXPECT_EQ(r.output.find("leave it"), std::string::npos) << r.output;
}

// --emit lights a material without editing the MTL, exactly as Ke would; --sky and --sun light an
// emitter-less scene; malformed or unknown values are usage errors naming what is accepted.
TEST(Cli, EmitSkyAndSunOptions) {
  auto dir = test::scratch_dir("cli-lights");
  write_light_over_floor((dir / "lf.obj").string(), LightOverFloor{});  // materials: black, light (Ke 1)
  const std::string obj = (dir / "lf.obj").string();
  Outcome ke = run("--device cpu --photons 20000 -q " + obj + " -o " + (dir / "ke.ply").string());
  ASSERT_EQ(ke.status, 0) << ke.output;
  // The same scene with Ke 0 in the MTL and --emit light=1.
  std::string mtl = slurp(dir / "lf.mtl");
  mtl.replace(mtl.rfind("Ke 1 1 1"), 8, "Ke 0 0 0");
  test::write_file(dir / "lf.mtl", mtl);
  Outcome dark = run("--device cpu --photons 20000 -q " + obj + " -o " + (dir / "dark.ply").string());
  EXPECT_EQ(dark.status, 1);
  EXPECT_NE(dark.output.find("no emitter"), std::string::npos) << dark.output;
  Outcome emit = run("--device cpu --photons 20000 -q --emit light=1 " + obj + " -o " + (dir / "emit.ply").string());
  ASSERT_EQ(emit.status, 0) << emit.output;
  EXPECT_EQ(slurp(dir / "ke.ply"), slurp(dir / "emit.ply"));
  Outcome unknown = run("--device cpu -q --emit lamp=1 " + obj + " -o " + (dir / "u.ply").string());
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.output.find("--emit: no material 'lamp' in the scene; its materials: black, light"),
            std::string::npos)
      << unknown.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "u.ply"));
  Outcome sky = run("--device cpu --photons 20000 -q --sky 1,0.9,0.8 --sun 0.3,1,0.2:3 " + obj + " -o " +
                    (dir / "sky.ply").string() + " --stats " + (dir / "sky.json").string());
  ASSERT_EQ(sky.status, 0) << sky.output;
  EXPECT_EQ(json_number(slurp(dir / "sky.json"), "distant_photons"), 20000);
  for (const char* bad : {"--sky 1,2", "--sky -1", "--up 0,0,0", "--sun 0,1,0", "--sun 0,1:1",
                          "--sun 0,1,0:1 --sun-diameter 95", "--emit light", "--emit =1"})
    EXPECT_EQ(run(std::string("--device cpu -q ") + bad + " " + obj + " -o " + (dir / "b.ply").string()).status, 2)
        << bad;
  EXPECT_FALSE(std::filesystem::exists(dir / "b.ply"));
}

// --device auto takes a GPU or accelerator OpenCL device where there is one, else the CPU path
// (PoCL on a CPU runs the same kernel slower, bench/interior.sh), and says which and why; the
// summary names every stage over 5% of the run, the refinement among them.
TEST(Cli, AutoDeviceSaysWhatItChoseAndTheSummaryNamesTheStages) {
  auto dir = test::scratch_dir("cli-auto");
  write_light_over_floor((dir / "lf.obj").string(), LightOverFloor{});
  const auto r = run("--photons 20000 " + (dir / "lf.obj").string() + " -o " + (dir / "lf.ply").string() + " --stats " +
                     (dir / "s.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  bool gpu = false;
  for (const ClDeviceInfo& d : list_cl_devices()) gpu = gpu || d.gpu;
  const AutoDevice a = choose_auto_device();
  EXPECT_EQ(a.opencl, gpu);
  if (!gpu) {
    EXPECT_NE(r.output.find("device: cpu (auto: "), std::string::npos) << r.output;
    EXPECT_NE(slurp(dir / "s.json").find("\"device\": \"cpu\""), std::string::npos);
  }
  EXPECT_NE(r.output.find(a.why), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("refinement "), std::string::npos) << "the refinement's time: " << r.output;
}
