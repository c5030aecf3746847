// Work the pipeline skips must not change its answer: second hits after convex meshes, two of three
// power channels in grey scenes, the boundary correction's area where the origin plane misses the
// disc, empty tile-patch pairs and patches facing away from a whole tile (the latter two are
// exercised by every run; the oracle tests cover them). The same crossings with and without.
#include <gtest/gtest.h>

#include <tpde/solution.h>
#include "estimate/estimator.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

TEST(Skips, ConvexSecondHitsLeaveResultsUnchanged) {
  auto dir = test::scratch_dir("skips");
  LRoom L;
  L.many_meshes = true;
  write_l_room((dir / "l.obj").string(), L);
  write_sphere_furnace((dir / "s.obj").string(), SphereFurnace{});
  for (const std::string& obj :
       {test::source_dir() + "/scenes/cornell-box.obj", (dir / "l.obj").string(), (dir / "s.obj").string()}) {
    LoadResult lr = load_obj(obj);
    Options o;
    o.device = DeviceSpec::parse("cpu");
    o.photons = 100000;
    Solution with = solve(lr.scene, o);
    o.skip_convex_second_hits = false;
    Solution without = solve(lr.scene, o);
    ASSERT_EQ(with.mesh.size(), without.mesh.size());
    for (size_t v = 0; v < with.mesh.size(); ++v) {
      ASSERT_EQ(with.hits[v], without.hits[v]) << obj << " vertex " << v;
      // Same crossings; the slab copies differ (a segment now ends at a convex hit), so the sums
      // are added in another order: equal to float rounding.
      for (int c = 0; c < 3; ++c)
        ASSERT_NEAR(with.irradiance[v][c], without.irradiance[v][c], 1e-6 * without.irradiance[v][c] + 1e-30)
            << obj << " vertex " << v;
    }
    EXPECT_EQ(without.stats.second_hits_skipped, 0u);
    if (obj.find("s.obj") == std::string::npos) {
      EXPECT_GT(with.stats.second_hits_skipped, with.stats.segments / 2) << obj;  // walls and boxes are convex
    } else {
      EXPECT_EQ(with.stats.convex_meshes, 0u) << "the inside of a sphere is not convex";
    }
  }
}

// Grey scenes (every Kd and Ke with equal channels) carry one power channel per ray: the same sums,
// bit for bit, in fewer bucket bytes; a coloured scene keeps three.
TEST(Skips, GreyScenesCarryOneChannelWithTheSameResult) {
  auto dir = test::scratch_dir("skips");
  FurnaceBox fb;
  fb.six_meshes = true;
  write_furnace_box((dir / "box.obj").string(), fb);
  LoadResult lr = load_obj((dir / "box.obj").string());
  for (const std::string device : {"cpu", "pocl"}) {
    if (device == "pocl" && !pocl_available()) {
      if (test::opencl_required()) ADD_FAILURE() << "TPDE_REQUIRE_OPENCL is set but PoCL is absent";
      continue;
    }
    Options o;
    o.device = DeviceSpec::parse(device);
    o.photons = 50000;
    Solution one = solve(lr.scene, o);
    o.grey_one_channel = false;
    Solution three = solve(lr.scene, o);
    EXPECT_EQ(one.stats.channels, 1);
    EXPECT_EQ(three.stats.channels, 3);
    EXPECT_LT(one.stats.bucket_bytes, three.stats.bucket_bytes);
    ASSERT_EQ(one.mesh.size(), three.mesh.size());
    for (size_t v = 0; v < one.mesh.size(); ++v) {
      ASSERT_EQ(one.hits[v], three.hits[v]) << device << " vertex " << v;
      for (int c = 0; c < 3; ++c) ASSERT_EQ(one.irradiance[v][c], three.irradiance[v][c]) << device << " vertex " << v;
    }
  }
  LoadResult box = load_obj(test::source_dir() + "/scenes/cornell-box.obj");
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.photons = 10000;
  EXPECT_EQ(solve(box.scene, o).stats.channels, 3) << "the Cornell box has coloured walls";
}

// The boundary correction computes a reachable area only for crossings whose origin plane cuts
// the disc (tests/test_disc_math.cpp shows that the skipped ones lose nothing); --stats counts them.
TEST(Skips, BoundaryCorrectionIsCountedWhereItApplies) {
  auto dir = test::scratch_dir("skips");
  FurnaceBox fb;
  write_furnace_box((dir / "box1.obj").string(), fb);
  LoadResult lr = load_obj((dir / "box1.obj").string());
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.photons = 50000;
  // Discs of the sphere rule's size (a fifth of a wall's width): the pilot's widest, five times
  // that, would be cut by the neighbouring walls nearly everywhere.
  o.radius_rule = RadiusRule::Sphere;
  Solution with = solve(lr.scene, o);
  EXPECT_GT(with.stats.boundary_corrected, 0u) << "segments leaving a neighbouring wall cut edge discs";
  EXPECT_LT(with.stats.boundary_corrected, with.stats.hits / 4) << "most crossings come from far walls";
  o.boundary_fix = false;
  EXPECT_EQ(solve(lr.scene, o).stats.boundary_corrected, 0u);
}
