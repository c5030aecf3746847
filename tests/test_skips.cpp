// Work the pipeline skips must not change its answer: second hits after convex meshes, empty
// tile-patch pairs and patches facing away from a whole tile (the latter two are exercised by
// every run; the oracle tests cover them). The same crossings with and without.
#include <gtest/gtest.h>

#include "pipeline.h"
#include "scene_gen.h"
#include "test_util.h"

using namespace tpde;

TEST(Skips, ConvexSecondHitsLeaveResultsUnchanged) {
  auto dir = test::scratch_dir("skips");
  LRoom L;
  L.many_meshes = true;
  write_l_room((dir / "l.obj").string(), L);
  write_sphere_furnace((dir / "s.obj").string(), SphereFurnace{});
  for (const std::string& obj : {test::source_dir() + "/scenes/cornell-box.obj", (dir / "l.obj").string(),
                                 (dir / "s.obj").string()}) {
    LoadResult lr = load_obj(obj);
    Options o;
    o.device = "cpu";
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
