// Memory (issue 12): with --memory the whole run's peak resident memory, measured by the kernel
// (the child's ru_maxrss), stays within the budget; what no number of passes can fit (an image, a
// refinement, a pass of 2^64 - 1 photons) is refused before any work, with or without a budget,
// instead of dying of bad_alloc or the OOM killer; without a budget the passes are planned for 1 GiB.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <vector>

#include <tpde/options.h>

#include "common/process_memory.h"
#include "scene/texture_mips.h"
#include "solve/memory_plan.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

struct Measured {
  int status = -1;    // exit status, -1 when killed
  uint64_t peak = 0;  // bytes
  double seconds = 0;
};

// tpde-cl with `args` (stdout and stderr to `log`), its exit status and peak resident memory.
Measured run_measured(const std::vector<std::string>& args, const std::string& log) {
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = test::spawn_cli(args, log);
  int st = 0;
  struct rusage ru {};
  Measured r;
  if (wait4(pid, &st, 0, &ru) == pid) {
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.peak = uint64_t(ru.ru_maxrss) * 1024;
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace

// Budgets that force several passes: the peak stays below each (tpde-cl once peaked at 2.3x its
// budget: the copies of each segment in the buckets, the tracer's second copy of every segment
// and the bucket build's scratch were not counted). The smaller budget is a little above what
// loading and setting up take (81 MB since the frames have 8 slabs, 65 MB with 5), which the run
// refuses to go under.
TEST(Memory, PeakResidentStaysWithinTheBudget) {
  auto dir = test::scratch_dir("memory");
  const std::string cb = test::source_dir() + "/scenes/cornell-box.obj";
  for (uint64_t budget : {uint64_t(90000000), uint64_t(160000000)}) {
    const std::string stats = (dir / ("s" + std::to_string(budget) + ".json")).string();
    const Measured r = run_measured({"--device", "cpu", "-q", "--photons", "400000", "--memory", std::to_string(budget),
                                     cb, "-o", (dir / "out.ply").string(), "--stats", stats},
                                    (dir / "log").string());
    ASSERT_EQ(r.status, 0) << test::slurp(dir / "log");
    EXPECT_LE(r.peak, budget) << "peak resident memory over the budget";
    EXPECT_EQ(test::slurp(stats).find("\"memory_passes\": 1,"), std::string::npos) << "the budget should force passes";
  }
}

// Light groups hold their own sums and solutions: on the furnished room (two lamps, refined to
// ~70 k vertices without a budget) the plan and the refinement keep room for them, so the peak stays
// within the budget (it was 4.6% over when the groups' last stage was not planned).
TEST(Memory, LightGroupsStayWithinTheBudget) {
  auto dir = test::scratch_dir("memory-groups");
  const std::string room = (dir / "room.obj").string();
  write_furnished_room(room, FurnishedRoom{});
  const uint64_t budget = 190000000;
  // With the spherical harmonics too (their direction sums and coefficients): unconstrained, this
  // room peaks at about 250 MB with both.
  for (const bool sh : {false, true}) {
    std::vector<std::string> args = {"--device",
                                     "cpu",
                                     "-q",
                                     "--groups",
                                     "emitters",
                                     "--memory",
                                     std::to_string(budget),
                                     room,
                                     "-o",
                                     (dir / "out.ply").string()};
    if (sh) args.push_back("--sh");
    const Measured r = run_measured(args, (dir / "log").string());
    ASSERT_EQ(r.status, 0) << test::slurp(dir / "log");
    EXPECT_LE(r.peak, budget) << "peak resident memory over the budget" << (sh ? " with --sh" : "");
  }
}

// Refusals that once ran into bad_alloc, the OOM killer or a silent zero: each exits 1 before any
// work (within seconds, in little memory), names what does not fit and writes nothing.
TEST(Memory, WhatCannotFitIsRefusedBeforeWork) {
  auto dir = test::scratch_dir("refuse");
  const std::string cb = test::source_dir() + "/scenes/cornell-box.obj", out = (dir / "out.ply").string();
  const std::pair<std::vector<std::string>, const char*> cases[] = {
      {{"--memory", "100000000", "--image", (dir / "i.png").string(), "--size", "16384x16384"},
       "cannot hold the outputs"},
      {{"--max-edge", "1e-6"}, "more than the memory can hold"},
      {{"--memory", "100000000", "--max-edge", "0.5"}, "more than the memory can hold"},
      {{"--photons", "18446744073709551615"}, "photons needs more than"},
      {{"--memory", "1000"}, "too small"},
  };
  for (const auto& [extra, words] : cases) {
    std::vector<std::string> args = {"--device", "cpu", "-q", cb, "-o", out};
    args.insert(args.end(), extra.begin(), extra.end());
    const Measured r = run_measured(args, (dir / "log").string());
    const std::string log = test::slurp(dir / "log");
    EXPECT_EQ(r.status, 1) << extra[1] << ": " << log;
    EXPECT_NE(log.find(words), std::string::npos) << extra[1] << ": " << log;
    EXPECT_LT(r.peak, uint64_t(200) << 20) << extra[1];
    EXPECT_FALSE(std::filesystem::exists(out)) << extra[1];
  }
}

// Without --memory the passes are planned for 1 GiB (issue 19): a billion photons at three
// segments each (about 200 GB of segment records) are split into passes of at most 1 GiB of
// records, whereas a budget as large as the machine's memory splits them only as far as that needs.
TEST(Memory, WithoutABudgetThePassesArePlannedForOneGiB) {
  Options o;
  o.photons = 1000000000;
  const double spp = 3.0,
               record_bytes = 1.1 * spp * 64.0;  // memory_plan.cpp: the pilot's margin, a record and its scratch
  const uint64_t passes = least_passes(o, spp);
  EXPECT_GE(double(passes), double(o.photons) * record_bytes / double(uint64_t(1) << 30));
  EXPECT_LE(double(passes), 2.0 * double(o.photons) * record_bytes / double(uint64_t(1) << 30));
  o.memory = uint64_t(1) << 40;
  EXPECT_EQ(least_passes(o, spp), 1u);
  // Past 2^16 passes, none are chosen automatically: the run is refused and names the pass.
  o.memory = 0;
  o.photons = ~uint64_t(0);
  EXPECT_THROW(least_passes(o, spp), std::runtime_error);
  o.passes = uint64_t(1) << 44;  // asked for (2^20 photons each): granted
  EXPECT_GE(least_passes(o, spp), o.passes);
}

namespace {

struct SharedScene {
  const char* name;
  const char* path;         // under shared_dir()/scenes
  const char* disc_radius;  // the default disc radius at 1 M photons (--stats "radius")
  bool sky;
  int budget_mb;      // --memory
  double edge_radii;  // --max-edge in disc radii
};

class SharedMaxEdge : public ::testing::TestWithParam<SharedScene> {};

}  // namespace

// Every shared scene refined to --max-edge at 2 or 4 default disc radii, then adaptively (--refine
// auto, which grows the mesh within what the memory still holds), within budgets of 1.5-2.5 times
// what the runs need: the peak stays within 1.1 times the budget. And refined to a sixteenth of a radius
// without --memory: the mesh would need more than the 1 GiB planned (Sponza's 0.15 once peaked at
// 2.8 GB), so the run is refused before work with the budget named, and writes nothing.
TEST_P(SharedMaxEdge, StaysWithinTheBudgetOrIsRefused) {
  const SharedScene sc = GetParam();
  const std::string obj = test::shared_dir() + "/scenes/" + sc.path;
  TPDE_SKIP_WITHOUT_SHARED(obj);
  auto dir = test::scratch_dir(std::string("memory-") + sc.name);
  const std::string out = (dir / "out.ply").string(), log = (dir / "log").string();
  const double r = std::stod(sc.disc_radius);
  const uint64_t budget = uint64_t(sc.budget_mb) << 20;
  std::vector<std::string> args = {"--device", "cpu", "-q", obj, "--photons", "200000", "-o", out};
  if (sc.sky) args.insert(args.end(), {"--sky", "1"});
  std::vector<std::string> fits = args;
  fits.insert(fits.end(),
              {"--memory", std::to_string(sc.budget_mb) + "M", "--max-edge", std::to_string(sc.edge_radii * r)});
  const Measured ok = run_measured(fits, log);
  ASSERT_EQ(ok.status, 0) << test::slurp(log);
  EXPECT_LE(double(ok.peak), 1.1 * double(budget)) << sc.name << ": peak resident memory over the budget";
  std::filesystem::remove(out);
  std::vector<std::string> fine = args;
  fine.insert(fine.end(), {"--max-edge", std::to_string(r / 16)});
  const Measured no = run_measured(fine, log);
  const std::string said = test::slurp(log);
  EXPECT_EQ(no.status, 1) << said;
  EXPECT_NE(said.find("more than the memory can hold"), std::string::npos) << said;
  EXPECT_NE(said.find("planned without --memory"), std::string::npos) << said;
  EXPECT_LT(no.peak, uint64_t(400) << 20) << sc.name << ": refused only after work";
  EXPECT_FALSE(std::filesystem::exists(out));
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, SharedMaxEdge,
    ::testing::Values(SharedScene{"CornellOriginal", "cornell-box-original/CornellBox-Original.obj", "0.0663", false,
                                  128, 2},
                      SharedScene{"CornellSphere", "cornell-box-sphere/CornellBox-Sphere.obj", "0.0622", false, 128, 2},
                      SharedScene{"MoriKnob", "mori-knob/testObj.obj", "0.509", false, 128, 2},
                      SharedScene{"Sponza", "sponza/sponza.obj", "0.790", true, 300, 4},
                      SharedScene{"Sibenik", "sibenik/sibenik.obj", "1.009", true, 300, 4}),
    [](const auto& info) { return std::string(info.param.name); });

// The textures' mip pyramids (built for the vertices' reflectance after the passes) are in the
// plan: their byte count is what TextureMips allocates, and a --memory that cannot hold them
// beside what is resident is refused before any work, naming them.
TEST(Memory, TextureMipPyramidsAreInThePlan) {
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {37, 20}, {256, 256}, {1000, 3}}) {
    tpde::Texture t;
    t.width = w, t.height = h;
    t.texels.assign(size_t(w) * h * 3, 128);
    const tpde::TextureMips mips(t);
    uint64_t held = 0;
    for (int level = 1; level < mips.levels(); ++level)
      held += uint64_t(mips.width(level)) * mips.height(level) * 3 * sizeof(float);
    EXPECT_EQ(tpde::TextureMips::bytes(w, h), held) << w << "x" << h;
  }
  tpde::Options o;
  const uint64_t resident = tpde::resident_bytes();
  o.memory = resident + (uint64_t(64) << 20);
  EXPECT_NO_THROW(tpde::check_texture_room(o, uint64_t(16) << 20));
  try {
    tpde::check_texture_room(o, uint64_t(256) << 20);
    ADD_FAILURE() << "a budget 64 MB over the resident set held a 256 MB pyramid";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("mip pyramids (268 MB"), std::string::npos) << e.what();
  }
  o.memory = 0;  // no budget: nothing to refuse
  EXPECT_NO_THROW(tpde::check_texture_room(o, uint64_t(1) << 40));
}
