// Two-sided surfaces: real files wind faces inconsistently, so every vertex whose mesh photons
// reach from behind gets a back-side estimate. The exact test is the polygon light over a black
// floor whose faces are reversed (normals down): its back must read what the front-facing floor
// reads on its front (the same photons, the same Lambert tolerance), and its front, facing away
// from everything, exactly nothing. On the CPU and on PoCL.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <tuple>
#include <vector>

#include "accuracy_check.h"
#include "common/vec.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

class ReversedFloor : public ::testing::TestWithParam<std::string> {};

using Key = std::tuple<float, float, float>;

}  // namespace

TEST_P(ReversedFloor, BackReadsWhatTheFrontFacingFloorReadsOnItsFront) {
  const std::string device = GetParam();
  if (device == "pocl") TPDE_SKIP_WITHOUT_POCL();
  auto dir = test::scratch_dir("reversed-" + device);
  LightOverFloor lf;  // floor 2 x 2, light 0.5 x 0.5 at height 0.5, radiance 1
  write_light_over_floor((dir / "up.obj").string(), lf);
  lf.floor_faces_down = true;
  write_light_over_floor((dir / "down.obj").string(), lf);
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.device = DeviceSpec::parse(device);
  o.photons = 400000;
  o.radius = 0.05f;
  const LoadResult up_scene = load_obj((dir / "up.obj").string()), down_scene = load_obj((dir / "down.obj").string());
  const Solution up = solve(up_scene.scene, o), down = solve(down_scene.scene, o);
  EXPECT_EQ(down.stats.two_sided_meshes, 1u) << "the reversed floor is hit from behind; nothing else is";

  const double a = lf.light_size / 2, L = lf.radiance;
  const std::vector<P3> light{{-a, lf.height, -a}, {-a, lf.height, a}, {a, lf.height, a}, {a, lf.height, -a}};
  const double phi = M_PI * L * lf.light_size * lf.light_size / double(o.photons);
  const double disc = M_PI * double(o.radius) * o.radius;
  auto world = [](const Solution& s, const Scene& sc, size_t v) {
    return P3{s.mesh.pos[v].x + sc.offset[0], s.mesh.pos[v].y + sc.offset[1], s.mesh.pos[v].z + sc.offset[2]};
  };
  std::map<Key, size_t> up_floor;
  for (size_t v = 0; v < up.mesh.size(); ++v) {
    const P3 x = world(up, up_scene.scene, v);
    if (std::fabs(x[1]) < 1e-6) up_floor[{float(x[0]), float(x[1]), float(x[2])}] = v;
  }
  test::PoissonCheck check;
  size_t matched = 0;
  for (size_t v = 0; v < down.mesh.size(); ++v) {
    const P3 x = world(down, down_scene.scene, v);
    if (std::fabs(x[1]) > 1e-6) continue;  // light vertices
    ASSERT_LT(down.mesh.nrm[v].y, -0.99f) << "the floor's normals point down";
    ASSERT_TRUE(down.two_sided[v]);
    // The side facing away from the light (and from everything else) sees nothing at all.
    EXPECT_EQ(down.hits[v], 0u) << "vertex " << v;
    EXPECT_EQ(down.irradiance[v][0], 0.0);
    // The back faces the light: Lambert, with the same tolerance as the front-facing floor's test.
    const double ref = lambert_floor_disc_average(light, x, o.radius, L);
    check.add(double(down.hits_back[v]), ref * disc / phi);
    EXPECT_NEAR(down.irradiance_back[v][0], phi * down.hits_back[v] / disc, 1e-6 * (1 + ref));
    // The same photons: the front-facing floor counts the same crossings on its front.
    const auto it = up_floor.find({float(x[0]), float(x[1]), float(x[2])});
    ASSERT_NE(it, up_floor.end());
    ++matched;
    EXPECT_EQ(down.hits_back[v], up.hits[it->second]) << "vertex at " << x[0] << ", " << x[2];
    EXPECT_NEAR(down.irradiance_back[v][0], up.irradiance[it->second][0], 1e-6 * up.irradiance[it->second][0]);
    EXPECT_EQ(up.hits_back[it->second], 0u);
  }
  EXPECT_EQ(matched, up_floor.size());
  check.finish();
}

INSTANTIATE_TEST_SUITE_P(Devices, ReversedFloor, ::testing::Values("cpu", "pocl"),
                         [](const auto& info) { return info.param; });

// --one-sided is the paper's estimator: the reversed floor reads nothing, and no back side is
// estimated anywhere; the front-facing floor is unchanged.
TEST(TwoSided, OneSidedGivesThePapersBehaviour) {
  auto dir = test::scratch_dir("one-sided");
  LightOverFloor lf;
  lf.floor_faces_down = true;
  write_light_over_floor((dir / "down.obj").string(), lf);
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.device = DeviceSpec::parse("cpu");
  o.photons = 50000;
  o.radius = 0.05f;
  o.one_sided = true;
  const LoadResult lr = load_obj((dir / "down.obj").string());
  const Solution s = solve(lr.scene, o);
  EXPECT_EQ(s.stats.two_sided_meshes, 0u);
  EXPECT_EQ(s.stats.back_hits, 0u);
  for (size_t v = 0; v < s.mesh.size(); ++v) {
    EXPECT_EQ(s.hits_back[v], 0u);
    if (s.mesh.material[v] == 0) {
      EXPECT_EQ(s.hits[v], 0u) << "the floor faces away from the light";
    }
  }
}

// Emitters are one-sided unless asked: with --two-sided-emitters a lamp halfway between a black
// floor and a black ceiling lights both, each by Lambert's formula for the lamp at radiance Le
// (the ceiling by symmetry), with half the photons each at twice the power; one-sided, the
// ceiling stays dark.
TEST(TwoSided, TwoSidedEmittersLightBothHalfSpacesByLambert) {
  auto dir = test::scratch_dir("two-sided-emitters");
  const double a = 0.25, h = 0.5, L = 1.0;
  ObjBuilder b;
  b.material("black", {0, 0, 0});
  b.material("lamp", {0, 0, 0}, {L, L, L});
  b.group("floor", "black");
  b.quad_facing({-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}, 16, 16, {0, 1, 0});
  b.group("ceiling", "black");
  b.quad_facing({-1, 2 * h, -1}, {1, 2 * h, -1}, {1, 2 * h, 1}, {-1, 2 * h, 1}, 16, 16, {0, 0, 0});
  b.group("lamp", "lamp");
  b.quad_facing({-a, h, -a}, {a, h, -a}, {a, h, a}, {-a, h, a}, 1, 1, {0, 0, 0});
  b.write((dir / "s.obj").string());
  const LoadResult lr = load_obj((dir / "s.obj").string());
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.device = DeviceSpec::parse("cpu");
  o.photons = 400000;
  o.radius = 0.05f;
  const std::vector<P3> lamp{{-a, h, -a}, {-a, h, a}, {a, h, a}, {a, h, -a}};
  const double disc = M_PI * double(o.radius) * o.radius;
  for (bool two : {false, true}) {
    o.two_sided_emitters = two;
    const Solution s = solve(lr.scene, o);
    // One-sided, every photon carries the lamp's power / N; two-sided, twice that.
    const double phi = (two ? 2.0 : 1.0) * M_PI * L * (2 * a) * (2 * a) / double(o.photons);
    test::PoissonCheck floor, ceiling;
    for (size_t v = 0; v < s.mesh.size(); ++v) {
      if (s.mesh.material[v] != 0) continue;
      const P3 x{s.mesh.pos[v].x + lr.scene.offset[0], s.mesh.pos[v].y + lr.scene.offset[1],
                 s.mesh.pos[v].z + lr.scene.offset[2]};
      const bool on_floor = x[1] < h;
      const double ref = lambert_floor_disc_average(lamp, {x[0], 0, x[2]}, o.radius, L);
      if (on_floor)
        floor.add(double(s.hits[v]), ref * disc / phi);
      else if (two)
        ceiling.add(double(s.hits[v]), ref * disc / phi);
      else
        EXPECT_EQ(s.hits[v], 0u) << "a one-sided lamp facing down lights nothing above it";
    }
    floor.finish();
    if (two) ceiling.finish();
  }
}

// The back side gets its own corrections (its crease clip probed on the back; the concave and
// unreachable-region tests on that side): a closed furnace box wound inside out, whose walls emit
// from both sides, is a furnace on the walls' backs, E = pi Le / (1 - rho) at every vertex, edges
// and corners included, whether the box is one mesh or six.
// With mixed winding (every other wall reversed) the inside is the front of some walls and the
// back of others, and the creases between them are clipped on the right side of each.
enum class Winding { InsideOut, InsideOutSixMeshes, Mixed };

class InsideOutFurnace : public ::testing::TestWithParam<Winding> {};

TEST_P(InsideOutFurnace, InsideIsUnbiasedAtEveryVertex) {
  auto dir = test::scratch_dir("inside-out");
  FurnaceBox fb;  // side 2, Le = 1, rho = 0.5
  fb.six_meshes = GetParam() != Winding::InsideOut;
  fb.fronts_outward = GetParam() != Winding::Mixed;
  fb.reversed_walls = GetParam() == Winding::Mixed ? 0b010101u : 0u;
  fb.res = 10;
  write_furnace_box((dir / "box.obj").string(), fb);
  const uint64_t N = 600000;
  const float r = 0.1f;
  const Solution s = test::solve_obj((dir / "box.obj").string(), N, r, [](Options& o) { o.two_sided_emitters = true; });
  // Each side of the 24-unit surface emits pi Le * 24; every segment inside carries the same power.
  const double phi = 2 * M_PI * 24 / double(N);
  test::PoissonCheck check;
  size_t backs = 0;
  for (size_t v = 0; v < s.mesh.size(); ++v) {
    // The inside is the side whose normal points to the centre; only walls whose back is inside
    // are hit from behind (the outside is open: nothing comes back).
    const bool back = dot(s.mesh.nrm[v], s.mesh.pos[v]) > 0.f;
    ASSERT_EQ(bool(s.two_sided[v]), back) << "vertex " << v;
    backs += back;
    check.add(double(back ? s.hits_back[v] : s.hits[v]), 2 * M_PI * (back ? s.disc_area_back : s.disc_area)[v] / phi);
  }
  check.finish(400);
  EXPECT_GT(backs, s.mesh.size() / 3);
  EXPECT_GT(s.stats.clipped_vertices, 0u) << "the edges' and corners' insides are clipped";
}

INSTANTIATE_TEST_SUITE_P(Windings, InsideOutFurnace,
                         ::testing::Values(Winding::InsideOut, Winding::InsideOutSixMeshes, Winding::Mixed),
                         [](const auto& info) {
                           return info.param == Winding::InsideOut            ? "inside_out_one_mesh"
                                  : info.param == Winding::InsideOutSixMeshes ? "inside_out_six_meshes"
                                                                              : "mixed_six_meshes";
                         });
