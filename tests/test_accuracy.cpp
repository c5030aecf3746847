// Accuracy against closed-form answers, through the whole pipeline (loader, tracer, buckets,
// CPU estimator).
//
// Tolerances come from photon counts (tests/accuracy_check.h): in both scenes every segment
// carries the same power phi (grey emitters; the floor is black; in the furnace rho/S = 1).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <tpde/solution.h>
#include "accuracy_check.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

using Check = test::PoissonCheck;

}  // namespace

TEST(Accuracy, PolygonLightOverBlackFloorMatchesLambert) {
  auto dir = test::scratch_dir("lambert");
  LightOverFloor lf;  // floor 2 x 2, light 0.5 x 0.5 at height 0.5, radiance 1
  lf.res = 16;
  write_light_over_floor((dir / "lf.obj").string(), lf);
  LoadResult lr = load_obj((dir / "lf.obj").string());
  Options o;
  o.photons = 1000000;
  o.radius = 0.05f;
  Solution sol = test::solve_obj((dir / "lf.obj").string(), o.photons, o.radius);
  const double L = lf.radiance;
  const std::vector<P3> light = light_over_floor_polygon(lf);
  const double phi = M_PI * L * lf.light_size * lf.light_size / double(o.photons);
  const double disc = M_PI * double(o.radius) * o.radius;
  Check check;
  for (size_t v = 0; v < sol.mesh.size(); ++v) {
    P3 x{sol.mesh.pos[v].x + lr.scene.offset[0], sol.mesh.pos[v].y + lr.scene.offset[1],
         sol.mesh.pos[v].z + lr.scene.offset[2]};
    if (std::fabs(x[1]) > 1e-6) continue;  // light vertices
    ASSERT_GT(sol.mesh.nrm[v].y, 0.99f);
    double ref = lambert_floor_disc_average(light, x, o.radius, L);
    check.add(double(sol.hits[v]), ref * disc / phi);
    EXPECT_NEAR(sol.irradiance[v][0], phi * sol.hits[v] / disc, 1e-6 * (1 + ref));
    EXPECT_EQ(sol.radiosity[v][1], 0.0) << "black floor";
  }
  check.finish();
}

class Furnace : public ::testing::TestWithParam<bool> {};

TEST_P(Furnace, InteriorIrradianceIsPiLeOverOneMinusRho) {
  auto dir = test::scratch_dir("furnace");
  FurnaceBox fb;  // side 2, Le 1, rho 0.5, 8 x 8 quads per wall
  fb.six_meshes = GetParam();
  write_furnace_box((dir / "box.obj").string(), fb);
  Options o;
  o.photons = 1000000;
  o.radius = 0.1f;
  Solution sol = test::solve_obj((dir / "box.obj").string(), o.photons, o.radius);
  const double exact = M_PI * fb.radiance / (1 - fb.reflectance);
  const double phi = M_PI * fb.radiance * 6 * fb.size * fb.size / double(o.photons);
  const double disc = M_PI * double(o.radius) * o.radius;
  Check check;
  for (size_t v = 0; v < sol.mesh.size(); ++v) {
    // Distance to the nearest edge of the cube: the second-largest |coordinate| gap to the wall.
    float3 p = sol.mesh.pos[v];
    float g[3] = {1 - std::fabs(p.x), 1 - std::fabs(p.y), 1 - std::fabs(p.z)};
    std::sort(g, g + 3);
    if (g[1] <= o.radius * 1.01f) continue;  // disc reaches another wall: bias, see issue on corrections
    check.add(double(sol.hits[v]), exact * disc / phi);
    EXPECT_NEAR(sol.radiosity[v][0], M_PI * fb.radiance + fb.reflectance * sol.irradiance[v][0], 1e-9 * exact);
  }
  check.finish();
  EXPECT_EQ(sol.stats.capped_photons, 0u);
}

INSTANTIATE_TEST_SUITE_P(OneOrSixMeshes, Furnace, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "six_meshes" : "one_mesh"; });

// --max-bounces k keeps the first k segments of each path (the emission and k - 1 bounces), so the
// furnace reads pi Le (1 + rho + ... + rho^(k-1)) instead of pi Le / (1 - rho), with the same
// Poisson check; a photon that survives the roulette at its k-th hit is stopped and counted in
// capped_photons, binomial with p = rho^k (each hit's roulette keeps it with probability rho):
// within 5 sqrt(N p (1 - p)) of N p.
TEST(Accuracy, MaxBouncesCutsTheFurnaceSeriesAndCountsTheCappedPhotons) {
  auto dir = test::scratch_dir("max-bounces");
  FurnaceBox fb;
  write_furnace_box((dir / "box.obj").string(), fb);
  for (const uint64_t k : {uint64_t(1), uint64_t(2)}) {
    static uint64_t bounces;
    bounces = k;
    const uint64_t photons = 400000;
    const float radius = 0.1f;
    Solution sol =
        test::solve_obj((dir / "box.obj").string(), photons, radius, [](Options& o) { o.max_bounces = bounces; });
    const double rho = fb.reflectance, exact = M_PI * fb.radiance * (1 - std::pow(rho, double(k))) / (1 - rho);
    const double phi = M_PI * fb.radiance * 6 * fb.size * fb.size / double(photons);
    const double disc = M_PI * double(radius) * radius;
    Check check;
    for (size_t v = 0; v < sol.mesh.size(); ++v) {
      float3 p = sol.mesh.pos[v];
      float g[3] = {1 - std::fabs(p.x), 1 - std::fabs(p.y), 1 - std::fabs(p.z)};
      std::sort(g, g + 3);
      if (g[1] <= radius * 1.01f) continue;  // whole discs only, as the furnace test above
      check.add(double(sol.hits[v]), exact * disc / phi);
    }
    check.finish();
    const double p = std::pow(rho, double(k)), n = double(photons);
    EXPECT_LE(std::fabs(double(sol.stats.capped_photons) - n * p), 5 * std::sqrt(n * p * (1 - p)))
        << "--max-bounces " << k << ": " << sol.stats.capped_photons << " capped, expected " << n * p;
  }
}
