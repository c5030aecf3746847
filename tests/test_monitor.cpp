// The caller's monitor (tpde/monitor.h): a solve reports each phase within its total, stops with
// Cancelled when asked (before it starts, or from the progress callback mid-phase), and gives the
// same output, bit for bit, as without a monitor. And make_scene (scenes from arrays): checked as
// files are, recentred, meshes grouped.
#include <gtest/gtest.h>

#include <map>
#include <mutex>

#include <tpde/load.h>
#include <tpde/monitor.h>
#include <tpde/solution.h>
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

Scene small_furnace() {
  auto dir = test::scratch_dir("monitor");
  FurnaceBox fb;
  fb.res = 4;
  write_furnace_box((dir / "box.obj").string(), fb);
  return load_obj((dir / "box.obj").string()).scene;
}

Options small_run() {
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.photons = 20000;
  o.refine = Refine::Auto;
  return o;
}

}  // namespace

TEST(Monitor, ReportsEveryPhaseWithinItsTotal) {
  const Scene s = small_furnace();
  std::mutex m;
  std::map<std::pair<std::string, uint64_t>, uint64_t> most;  // (phase, total): most done
  bool within = true;
  Monitor mon;
  mon.progress = [&](const std::string& phase, uint64_t done, uint64_t total) {
    std::lock_guard<std::mutex> lock(m);
    within = within && done <= total;
    uint64_t& d = most[{phase, total}];
    d = std::max(d, done);
  };
  Options o = small_run();
  o.monitor = &mon;
  solve(s, o);
  EXPECT_TRUE(within);
  for (const auto& [key, done] : most)
    EXPECT_EQ(done, key.second) << key.first << " ends at its total";  // the refinement's shadow rays: one per round
  // Each stage reports (a label may carry its pass: "tracing 1/3" where the memory plan takes passes).
  for (const std::string phase : {"tracing", "estimating", "shadow rays"}) {
    bool seen = false;
    for (const auto& entry : most) seen = seen || entry.first.first.rfind(phase, 0) == 0;
    EXPECT_TRUE(seen) << phase;
  }
}

TEST(Monitor, CancelStopsTheSolveWithCancelled) {
  const Scene s = small_furnace();
  Monitor before;
  before.cancel = true;
  Options o = small_run();
  o.monitor = &before;
  EXPECT_THROW(solve(s, o), Cancelled);
  // Mid-phase, from the callback of a worker thread.
  Monitor during;
  during.progress = [&](const std::string& phase, uint64_t, uint64_t) {
    if (phase.rfind("tracing", 0) == 0) during.cancel = true;  // "tracing 1/3" where the memory plan takes passes
  };
  o.monitor = &during;
  o.photons = 2000000;
  o.passes = 2;  // labels "tracing 1/2": as a memory plan of several passes makes them
  EXPECT_THROW(solve(s, o), Cancelled);
}

TEST(Monitor, OutputIsTheSameWithOrWithoutOne) {
  const Scene s = small_furnace();
  Options o = small_run();
  const Solution plain = solve(s, o);
  Monitor mon;
  mon.progress = [](const std::string&, uint64_t, uint64_t) {};
  o.monitor = &mon;
  const Solution watched = solve(s, o);
  EXPECT_EQ(plain.irradiance, watched.irradiance);
  EXPECT_EQ(plain.irradiance_stderr, watched.irradiance_stderr);
}

TEST(ArrayScene, IsCheckedRecentredAndGroupedByMesh) {
  ArrayScene a;
  // Two triangles of mesh 1, then one of mesh 0, around (10, 0, 0); vertex 5 is used by no face.
  a.positions = {9, 0, 0, 11, 0, 0, 11, 1, 0, 9, 1, 0, 10, 2, 0, 1e30, 0, 0};
  a.triangles = {0, 1, 2, 0, 2, 3, 3, 2, 4};
  Material grey;
  grey.kd = {0.5f, 0.5f, 0.5f};
  Material lamp;
  lamp.ke = {1.f, 1.f, 1.f};
  a.materials = {grey, lamp};
  a.material_of = {0, 0, 1};
  a.mesh_of = {1, 1, 0};
  a.mesh_names = {"lamp", "floor"};
  const Scene s = make_scene("arrays", a).scene;
  EXPECT_EQ(s.positions.size(), 5u);  // the unused far vertex is not the scene's
  EXPECT_DOUBLE_EQ(s.offset[0], 10.0);
  EXPECT_DOUBLE_EQ(s.offset[1], 1.0);
  ASSERT_EQ(s.meshes.size(), 2u);
  EXPECT_EQ(s.meshes[0].name, "lamp");
  EXPECT_EQ(s.meshes[0].tri_count, 1u);
  EXPECT_EQ(s.triangles[0].material, 1u);
  EXPECT_EQ(s.meshes[1].name, "floor");
  EXPECT_EQ(s.meshes[1].tri_count, 2u);
  EXPECT_EQ(s.emitter_count(), 1u);

  auto refused = [](ArrayScene b, const std::string& words) {
    try {
      make_scene("arrays", b);
      ADD_FAILURE() << "accepted: " << words;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("arrays: ", 0), 0u) << e.what();
    }
  };
  ArrayScene bad = a;
  bad.triangles[8] = 6;
  refused(bad, "names vertex 6");
  bad = a;
  bad.materials[0].kd[1] = 1.5f;
  refused(bad, "[0, 1]");
  bad = a;
  bad.positions[3] = std::nan("");
  refused(bad, "not finite");
  bad = a;
  bad.triangles = {0, 1, 5};
  bad.material_of = {0}, bad.mesh_of = {};
  refused(bad, "beyond 1e17");
  bad = a;
  bad.material_of = {0, 2, 0};
  refused(bad, "past the 2 materials");
}
