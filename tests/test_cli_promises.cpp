// What tpde-cl promises a user, kept by its command line (issue 35): no output replaces an input
// the scene read (an OBJ's textures included); --emit refuses what MTL Ke refuses; --sun-diameter
// is refused when malformed or without --sun; a first Ctrl-C during the rounds writes the result
// of the rounds completed, whole, and exits 130, a second one writes nothing; --target-error is
// never met on one photon or an unlit scene; a refinement the memory budget cuts says so.
#include <gtest/gtest.h>
#include <stb/stb_image_write.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "output/ply_reader.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

test::CliOutcome run(const std::string& args) { return test::run_cli(args); }

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) { return test::spawn_cli(args, log); }

// Whether `text` appears in `log` within `seconds`.
bool wait_for(const fs::path& log, const std::string& text, double seconds) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    if (test::slurp(log).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

// The child's exit status within `seconds` (-1 killed by a signal); past them it is killed and -2.
int wait_exit(pid_t pid, double seconds) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  int st = 0;
  while (Clock::now() < end) {
    if (waitpid(pid, &st, WNOHANG) == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &st, 0);
  return -2;
}

// Temporaries an interrupted batch could leave beside its targets.
int temporaries(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string().rfind(".tpde-", 0) == 0;
  return n;
}

// Rounds of 20,000 photons in the furnace (a fraction of a second each), logged ("round N:") so
// that a test can interrupt after some are complete; the time limit is far beyond any test's run.
std::vector<std::string> rounds_run(const fs::path& dir) {
  FurnaceBox fb;
  fb.six_meshes = true;
  write_furnace_box((dir / "box.obj").string(), fb);
  return {"--device",
          "cpu",
          "--photons",
          "20000",
          "--time-limit",
          "60",
          (dir / "box.obj").string(),
          "-o",
          (dir / "box.ply").string(),
          "--stats",
          (dir / "s.json").string()};
}

}  // namespace

// An OBJ's map_Kd texture is an input like the OBJ and its MTL; naming it as --image or
// --stats is a usage error before any work, and the texture stays as it was.
TEST(CliPromises, AnOutputOverAnObjTextureIsRefusedBeforeWork) {
  auto dir = test::scratch_dir("promise-texture");
  fs::create_directories(dir / "maps");
  const std::vector<uint8_t> rgb = {200, 100, 50, 50, 100, 200, 90, 90, 90, 10, 20, 30};
  ASSERT_NE(stbi_write_png((dir / "maps" / "t.png").c_str(), 2, 2, 3, rgb.data(), 6), 0);
  const std::string before = test::slurp(dir / "maps" / "t.png");
  FurnaceBox fb;
  fb.mtl_extra = "map_Kd maps/t.png";
  fb.uv_repeats = 1;
  write_furnace_box((dir / "box.obj").string(), fb);
  const LoadResult lr = load_obj((dir / "box.obj").string());
  ASSERT_EQ(lr.scene.textures.size(), 1u) << "the texture should load";
  for (const char* flag : {"--image", "--stats"}) {
    const test::CliOutcome r = run(std::string("--device cpu --photons 1000 ") + (dir / "box.obj").string() + " -o " +
                                   (dir / "box.ply").string() + " " + flag + " " + (dir / "maps" / "t.png").string());
    EXPECT_EQ(r.status, 2) << flag << ": " << r.output;
    EXPECT_NE(r.output.find(std::string(flag) + ": "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("is the input"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("photons,"), std::string::npos) << "refused before any work: " << r.output;
    EXPECT_EQ(test::slurp(dir / "maps" / "t.png"), before) << flag << " replaced the texture";
    EXPECT_FALSE(fs::exists(dir / "box.ply")) << flag;
  }
}

// --emit refuses exactly the radiances an MTL's Ke refuses (1e39 as out of range, not as
// malformed), in the same words.
TEST(CliPromises, EmitRefusesWhatMtlKeRefuses) {
  auto dir = test::scratch_dir("promise-emit");
  write_light_over_floor((dir / "lf.obj").string(), LightOverFloor{});
  const std::string mtl = test::slurp(dir / "lf.mtl");
  ASSERT_NE(mtl.find("newmtl light"), std::string::npos) << mtl;
  for (const char* bad : {"1e-40", "1e-39", "1e39", "-1", "1,1,1e-40"}) {
    const test::CliOutcome e = run(std::string("--device cpu --photons 1000 --emit light=") + bad + " " +
                                   (dir / "lf.obj").string() + " -o " + (dir / "e.ply").string());
    EXPECT_EQ(e.status, 2) << bad << ": " << e.output;
    EXPECT_NE(e.output.find("must be 0 or between 1.2e-38 and 1e38"), std::string::npos) << bad << ": " << e.output;
    std::string ke = bad;
    for (char& c : ke) c = c == ',' ? ' ' : c;
    // The same value as the MTL's Ke (a copy of the scene whose light's Ke line says it).
    std::string changed = mtl;
    const size_t at = changed.find("Ke ", changed.find("newmtl light"));
    ASSERT_NE(at, std::string::npos) << mtl;
    changed.replace(at, changed.find('\n', at) - at, "Ke " + ke);
    test::write_file(dir / "lf.mtl", changed);
    const test::CliOutcome k =
        run("--device cpu --photons 1000 " + (dir / "lf.obj").string() + " -o " + (dir / "k.ply").string());
    test::write_file(dir / "lf.mtl", mtl);
    EXPECT_EQ(k.status, 1) << bad << ": " << k.output;
    EXPECT_NE(k.output.find("must be 0 or between 1.2e-38 and 1e38"), std::string::npos) << bad << ": " << k.output;
    EXPECT_FALSE(fs::exists(dir / "e.ply") || fs::exists(dir / "k.ply")) << bad;
  }
  const test::CliOutcome ok = run("--device cpu --photons 1000 -q --emit light=1.2e-38,0,1e38 " +
                                  (dir / "lf.obj").string() + " -o " + (dir / "ok.ply").string());
  EXPECT_EQ(ok.status, 0) << ok.output;
}

// --sun-diameter is checked with or without --sun, and refused without one: it would be ignored.
TEST(CliPromises, SunDiameterIsCheckedAndNeedsASun) {
  auto dir = test::scratch_dir("promise-sun");
  SquareOverFloor sq;
  sq.res = 4;
  write_square_over_floor((dir / "sq.obj").string(), sq);
  const std::string scene = (dir / "sq.obj").string() + " -o " + (dir / "sq.ply").string();
  for (const char* bad : {"nan", "banana", "-1", "91", "inf"}) {
    const test::CliOutcome r = run(std::string("--device cpu --sun 0,1,0:1 --sun-diameter ") + bad + " " + scene);
    EXPECT_EQ(r.status, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find("--sun-diameter: must be a number from 0 to 90"), std::string::npos) << r.output;
    const test::CliOutcome alone = run(std::string("--device cpu --sky 1 --sun-diameter ") + bad + " " + scene);
    EXPECT_EQ(alone.status, 2) << bad << ": " << alone.output;
    EXPECT_NE(alone.output.find("--sun-diameter: must be a number from 0 to 90"), std::string::npos) << alone.output;
  }
  const test::CliOutcome no_sun = run("--device cpu --sky 1 --sun-diameter 2 " + scene);
  EXPECT_EQ(no_sun.status, 2) << no_sun.output;
  EXPECT_NE(no_sun.output.find("--sun-diameter: needs --sun"), std::string::npos) << no_sun.output;
  EXPECT_FALSE(fs::exists(dir / "sq.ply"));
  const test::CliOutcome sun = run("--device cpu --photons 2000 -q --sun 0,1,0:1 --sun-diameter 2 " + scene);
  EXPECT_EQ(sun.status, 0) << sun.output;
  EXPECT_TRUE(fs::exists(dir / "sq.ply"));
}

// A first SIGINT after some rounds are complete ends the rounds, and the result of those
// is written whole (the refinement and every output as usual), said so, with exit status 130.
TEST(CliPromises, AFirstInterruptInRoundsWritesTheResultSoFar) {
  auto dir = test::scratch_dir("promise-sigint");
  const fs::path log = dir / "log.txt";
  const pid_t pid = spawn(rounds_run(dir), log);
  ASSERT_GT(pid, 0);
  if (!wait_for(log, "round 2:", 8)) {
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    FAIL() << "no second round within 8 s: " << test::slurp(log);
  }
  ASSERT_EQ(kill(pid, SIGINT), 0);
  const int status = wait_exit(pid, 8);
  const std::string said = test::slurp(log);
  EXPECT_EQ(status, 130) << said;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(said, m, std::regex("interrupted: writing the result of the (\\d+) rounds completed")))
      << said;
  const int rounds = std::stoi(m[1]);
  EXPECT_GE(rounds, 2) << said;
  EXPECT_NE(said.find("interrupted after " + std::to_string(rounds) + " rounds"), std::string::npos) << said;
  EXPECT_EQ(said.find("no output written"), std::string::npos) << said;
  const std::string json = test::slurp(dir / "s.json");
  EXPECT_NE(json.find("\"stopped_by\": \"interrupt\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"rounds\": " + std::to_string(rounds) + ","), std::string::npos) << json;
  EXPECT_NE(json.find("\"photons\": " + std::to_string(20000 * rounds) + ","), std::string::npos) << json;
  const PlyFile ply = read_ply((dir / "box.ply").string());  // throws unless whole
  EXPECT_GT(ply.faces.size(), 0u);
  EXPECT_EQ(temporaries(dir), 0);
}

// A second SIGINT does what any SIGINT outside the rounds does: nothing is written, no
// temporary is left, exit status 130.
TEST(CliPromises, ASecondInterruptAbortsWritingNothing) {
  auto dir = test::scratch_dir("promise-sigint2");
  const fs::path log = dir / "log.txt";
  std::vector<std::string> args = rounds_run(dir);
  // A render large enough that the outputs cannot be complete by the time the second SIGINT comes.
  for (const char* a : {"--image", "", "--size", "2000x2000"}) args.push_back(a);
  args[args.size() - 3] = (dir / "box.png").string();
  const pid_t pid = spawn(args, log);
  ASSERT_GT(pid, 0);
  const bool rounds = wait_for(log, "round 2:", 8);
  if (rounds) kill(pid, SIGINT);
  const bool first = rounds && wait_for(log, "interrupted: ending the rounds", 4);
  if (first) kill(pid, SIGINT);
  const int status = wait_exit(pid, 8);
  const std::string said = test::slurp(log);
  ASSERT_TRUE(rounds) << "no second round within 8 s: " << said;
  ASSERT_TRUE(first) << "the first SIGINT said nothing: " << said;
  EXPECT_EQ(status, 130) << said;
  EXPECT_NE(said.find("interrupted; no output written"), std::string::npos) << said;
  EXPECT_EQ(said.find("interrupted: writing the result of the"), std::string::npos) << said;
  for (const char* f : {"box.ply", "box.png", "s.json"}) EXPECT_FALSE(fs::exists(dir / f)) << f;
  EXPECT_EQ(temporaries(dir), 0);
}

// SIGTERM and SIGHUP are not a user's Ctrl-C: after rounds are complete they still end the run at
// once, writing nothing (a service manager's stop, a closed terminal), exit 128 + the signal.
TEST(CliPromises, TerminateOrHangUpInRoundsWritesNothing) {
  for (const int sig : {SIGTERM, SIGHUP}) {
    auto dir = test::scratch_dir("promise-sig" + std::to_string(sig));
    const fs::path log = dir / "log.txt";
    const pid_t pid = spawn(rounds_run(dir), log);
    ASSERT_GT(pid, 0);
    const bool rounds = wait_for(log, "round 2:", 8);
    if (rounds) kill(pid, sig);
    const int status = wait_exit(pid, 8);
    const std::string said = test::slurp(log);
    ASSERT_TRUE(rounds) << "no second round within 8 s: " << said;
    EXPECT_EQ(status, 128 + sig) << said;
    EXPECT_NE(said.find("interrupted; no output written"), std::string::npos) << said;
    EXPECT_EQ(said.find("interrupted: ending the rounds"), std::string::npos) << said;
    for (const char* f : {"box.ply", "s.json"}) EXPECT_FALSE(fs::exists(dir / f)) << f;
    EXPECT_EQ(temporaries(dir), 0);
  }
}

// A SIGINT before the first round is complete has no result to write: it ends the run at once.
TEST(CliPromises, AnInterruptBeforeAnyRoundIsCompleteWritesNothing) {
  auto dir = test::scratch_dir("promise-sigint0");
  const fs::path log = dir / "log.txt";
  std::vector<std::string> args = rounds_run(dir);
  args[3] = "4000000";  // a first round of seconds
  const pid_t pid = spawn(args, log);
  ASSERT_GT(pid, 0);
  const bool tracing = wait_for(log, "device: ", 8);
  if (tracing) kill(pid, SIGINT);
  const int status = wait_exit(pid, 8);
  const std::string said = test::slurp(log);
  ASSERT_TRUE(tracing) << said;
  EXPECT_EQ(said.find("round 1:"), std::string::npos) << "the first round ended before the SIGINT: " << said;
  EXPECT_EQ(status, 130) << said;
  EXPECT_NE(said.find("interrupted; no output written"), std::string::npos) << said;
  for (const char* f : {"box.ply", "s.json"}) EXPECT_FALSE(fs::exists(dir / f)) << f;
}

// Rounds of one photon (whose spread is 0) never meet a target, nor does a scene no photon
// lights; both run to the time limit, and the CLI claims no error for either.
TEST(CliPromises, TargetErrorIsNotClaimedOnOnePhotonOrAnUnlitScene) {
  auto dir = test::scratch_dir("promise-target");
  FurnaceBox fb;
  fb.six_meshes = true;
  write_furnace_box((dir / "box.obj").string(), fb);
  const test::CliOutcome one =
      run("--device cpu --direct photons --photons 1 --radius 0.1 --target-error 0.5 --time-limit 0.5 " +
          (dir / "box.obj").string() + " -o " + (dir / "box.ply").string() + " --stats " + (dir / "b.json").string());
  ASSERT_EQ(one.status, 0) << one.output;
  EXPECT_EQ(one.output.find("target error reached"), std::string::npos) << one.output;
  EXPECT_NE(one.output.find("time limit reached"), std::string::npos) << one.output;
  EXPECT_NE(one.output.find("photons in all: too few disc crossings to measure the error"), std::string::npos)
      << one.output;
  EXPECT_NE(test::slurp(dir / "b.json").find("\"stopped_by\": \"time\""), std::string::npos);
  LightOverFloor lf;
  lf.floor_faces_down = true;  // one-sided, the floor's front faces away from the light: nothing lit
  write_light_over_floor((dir / "dark.obj").string(), lf);
  const test::CliOutcome dark =
      run("--device cpu --one-sided --photons 1000 --target-error 0.05 --time-limit 0.5 " +
          (dir / "dark.obj").string() + " -o " + (dir / "dark.ply").string() + " --stats " + (dir / "d.json").string());
  ASSERT_EQ(dark.status, 0) << dark.output;
  EXPECT_EQ(dark.output.find("target error reached"), std::string::npos) << dark.output;
  EXPECT_NE(dark.output.find("time limit reached"), std::string::npos) << dark.output;
  EXPECT_EQ(dark.output.find("relative standard error 0%"), std::string::npos) << dark.output;
  EXPECT_NE(dark.output.find("photons in all: no vertex side is lit"), std::string::npos) << dark.output;
  EXPECT_NE(test::slurp(dir / "d.json").find("\"stopped_by\": \"time\""), std::string::npos);
}

// A refinement the memory budget cuts short says so, and what would help. The budget is
// the least the run accepts, found from its own refusals ("needs X MB or more"): the solve then
// fits, with a few MB to spare, while the full refinement of the light's penumbra on the floor
// adds about 21,000 vertices of about a kilobyte each.
TEST(CliPromises, ARefinementTheMemoryCutsShortSaysSo) {
  auto dir = test::scratch_dir("promise-refine");
  write_light_over_floor((dir / "lf.obj").string(), LightOverFloor{});
  auto solve = [&](const std::string& memory) {
    std::filesystem::remove(dir / "s.json");
    return run("--device cpu --photons 20000 --memory " + memory + " " + (dir / "lf.obj").string() + " -o " +
               (dir / "lf.ply").string() + " --stats " + (dir / "s.json").string());
  };
  auto refined = [&] {
    std::smatch m;
    const std::string json = test::slurp(dir / "s.json");
    return std::regex_search(json, m, std::regex("\"refined_vertices\": (\\d+)")) ? std::stoll(m[1]) : -1LL;
  };
  const test::CliOutcome full = solve("1G");
  ASSERT_EQ(full.status, 0) << full.output;
  EXPECT_EQ(full.output.find("the memory budget"), std::string::npos) << full.output;
  const long long all = refined();
  ASSERT_GT(all, 10000) << full.output;
  double budget = 1e6;
  test::CliOutcome tight{};
  for (int attempt = 0; attempt < 8; ++attempt) {
    tight = solve(std::to_string(uint64_t(budget)));
    if (tight.status == 0) break;
    // "... already took X MB", "... need about X MB", "... needs X MB or more": the last figure.
    std::smatch m;
    std::string rest = tight.output, figure;
    while (std::regex_search(rest, m, std::regex("([0-9.]+) MB"))) figure = m[1], rest = m.suffix();
    ASSERT_EQ(tight.status, 1) << tight.output;
    ASSERT_FALSE(figure.empty()) << tight.output;
    budget = std::max(budget * 1.01, std::stod(figure) * 1e6 * 1.01 + 2e5);
  }
  ASSERT_EQ(tight.status, 0) << "no budget accepted up to " << budget << " bytes: " << tight.output;
  EXPECT_LT(refined(), all) << tight.output;
  EXPECT_NE(tight.output.find("warning: "), std::string::npos) << tight.output;
  EXPECT_TRUE(tight.output.find("the memory budget stopped --refine auto after") != std::string::npos ||
              tight.output.find("--refine auto split nothing: the memory budget") != std::string::npos)
      << tight.output;
  EXPECT_NE(tight.output.find("a larger --memory would"), std::string::npos) << tight.output;
}

// tpde-scene writes the scenes README and docs/reference.md name: `cornell-box` at its default cell
// is the bundled scenes/cornell-box.obj and .mtl byte for byte (README: "written by tpde-scene");
// `furnace --six --rho R` and `light-over-floor --res N` are the generators' scenes with those
// settings, byte for byte; a missing output is a usage error (exit 2).
TEST(CliPromises, TpdeSceneWritesTheBundledSceneAndTheGeneratorsScenes) {
  auto dir = test::scratch_dir("tpde-scene");
  const std::string tool = TPDE_SCENE_TOOL;
  const fs::path cb = dir / "cornell-box.obj";
  ASSERT_EQ(test::run_shell(tool + " cornell-box " + cb.string()).status, 0);
  const std::string bundled = test::source_dir() + "/scenes/cornell-box";
  EXPECT_EQ(test::slurp(cb), test::slurp(bundled + ".obj")) << "scenes/cornell-box.obj";
  EXPECT_EQ(test::slurp(dir / "cornell-box.mtl"), test::slurp(bundled + ".mtl")) << "scenes/cornell-box.mtl";

  FurnaceBox fb;
  fb.six_meshes = true;
  fb.reflectance = 0.3;
  write_furnace_box((dir / "want-furnace.obj").string(), fb);
  ASSERT_EQ(test::run_shell(tool + " furnace --six --rho 0.3 " + (dir / "furnace.obj").string()).status, 0);
  auto without_mtllib = [](std::string s) { return s.substr(s.find('\n', s.find("mtllib"))); };
  EXPECT_EQ(without_mtllib(test::slurp(dir / "furnace.obj")), without_mtllib(test::slurp(dir / "want-furnace.obj")));
  EXPECT_EQ(test::slurp(dir / "furnace.mtl"), test::slurp(dir / "want-furnace.mtl"));
  EXPECT_EQ(load_obj((dir / "furnace.obj").string()).scene.meshes.size(), 6u);

  LightOverFloor lf;
  lf.res = 7;
  write_light_over_floor((dir / "want-lf.obj").string(), lf);
  ASSERT_EQ(test::run_shell(tool + " light-over-floor --res 7 " + (dir / "lf.obj").string()).status, 0);
  EXPECT_EQ(without_mtllib(test::slurp(dir / "lf.obj")), without_mtllib(test::slurp(dir / "want-lf.obj")));

  EXPECT_EQ(test::run_shell(tool + " furnace").status, 2);
  EXPECT_EQ(test::run_shell(tool).status, 2);
}
