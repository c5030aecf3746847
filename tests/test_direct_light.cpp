// Direct light by shadow rays (--direct rays, the default; trace/direct_light.h) against exact
// answers, on the CPU path and PoCL. Where nothing reflects (black floors) the whole irradiance is
// direct and must match Lambert's formula at the vertex itself (no disc smoothing), within kT of
// the shadow rays' own standard errors and 0.5% RMS; the umbra under a low occluder is exactly 0.
// Those errors come from the spread of 16 independent replicates' means: with 15 degrees of
// freedom, |error| / se follows Student's t, which passes 5.3 once in 10^4 (4.3, a normal's, in 60). In the furnace
// the discs carry every bounce but the first: their crossings are Poisson counts of the exact
// indirect part pi Le rho / (1 - rho), checked against the photon counts, not the solver's error.
#include <gtest/gtest.h>

#include <cmath>

#include "accuracy_check.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

constexpr double kT = 5.3;  // Student's t, 15 degrees of freedom, two-sided 1e-4

P3 world(const LoadResult& lr, const Solution& s, size_t v) {
  const float3 p = s.mesh.pos[v];
  return {p.x + lr.scene.offset[0], p.y + lr.scene.offset[1], p.z + lr.scene.offset[2]};
}

Options rays_options(const std::string& device) {
  Options o;
  o.device = DeviceSpec::parse(device);
  o.photons = 200000;
  o.radius = 0.05;
  o.direct = Direct::Rays;
  o.refine = Refine::None;  // the shadow rays at the mesh as written (test_defaults.cpp: refined)
  return o;
}

class DirectRays : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (GetParam() == "pocl") TPDE_SKIP_WITHOUT_POCL();
  }
};

}  // namespace

TEST_P(DirectRays, LightOverABlackFloorIsLambertAtTheVertex) {
  auto dir = test::scratch_dir("direct-lambert");
  LightOverFloor lf;
  lf.res = 16;
  write_light_over_floor((dir / "lf.obj").string(), lf);
  const LoadResult lr = load_obj((dir / "lf.obj").string());
  Options o = rays_options(GetParam());
  o.direct_samples = 1024;  // 0.5% RMS needs this many: the error of 128 samples is about 1.3%
  const Solution sol = solve(lr.scene, o);
  const std::vector<P3> light = light_over_floor_polygon(lf);
  double se2 = 0, ref2 = 0, z2 = 0;
  int n = 0;
  for (size_t v = 0; v < sol.mesh.size(); ++v) {
    const P3 x = world(lr, sol, v);
    if (std::fabs(x[1]) > 1e-6) continue;
    const double ref = lambert_irradiance(light, x, {0, 1, 0}, lf.radiance), e = sol.irradiance[v][0];
    const double sigma = sol.irradiance_stderr[v][0];
    EXPECT_LE(std::fabs(e - ref), kT * sigma + 1e-9) << "at " << x[0] << ", " << x[2];
    EXPECT_EQ(sol.hits[v], 0u) << "nothing reflects: the discs see no photon";
    EXPECT_EQ(sol.irradiance_direct[v][0], e);
    se2 += (e - ref) * (e - ref), ref2 += ref * ref, ++n;
    if (sigma > 0) z2 += (e - ref) * (e - ref) / (sigma * sigma);
  }
  ASSERT_GT(n, 200);
  EXPECT_LT(std::sqrt(se2 / ref2), 0.005) << "RMS relative error";
  // Honest error bars: z^2 has mean 15/13 and standard deviation 1.84 for Student's t with 15
  // degrees of freedom, so its mean over n vertices lies within 6 * 1.84 / sqrt(n) of 1.15.
  std::printf("mean z^2 over %d vertices: %.2f\n", n, z2 / n);
  EXPECT_LT(z2 / n, 15.0 / 13 + 6 * 1.84 / std::sqrt(double(n))) << "the error bars understate the error";
  EXPECT_GT(z2 / n, 15.0 / 13 - 6 * 1.84 / std::sqrt(double(n))) << "the error bars overstate the error";
}

TEST_P(DirectRays, LowOccluderUmbraIsZeroAndItsPenumbraLambert) {
  auto dir = test::scratch_dir("direct-occluder");
  LowOccluder lo;
  lo.res = 40;
  lo.gap = 0.25;  // a penumbra 0.12 wide, over several vertices
  write_low_occluder((dir / "oc.obj").string(), lo);
  const LoadResult lr = load_obj((dir / "oc.obj").string());
  Options o = rays_options(GetParam());
  o.direct_samples = 256;  // stratified replicates well under 0.5%
  const Solution sol = solve(lr.scene, o);
  const double a = lo.light / 2;
  const std::vector<P3> light{{-a, lo.height, -a}, {-a, lo.height, a}, {a, lo.height, a}, {a, lo.height, -a}};
  int umbra = 0, penumbra = 0;
  for (size_t v = 0; v < sol.mesh.size(); ++v) {
    const P3 x = world(lr, sol, v);
    if (std::fabs(x[1]) > 1e-6 || sol.mesh.nrm[v].y < 0.99f) continue;
    const double ref = low_occluder_irradiance(lo, x[0], x[2]), e = sol.irradiance[v][0];
    if (ref == 0) {
      EXPECT_EQ(e, 0.0) << "umbra at " << x[0] << ", " << x[2];
      ++umbra;
      continue;
    }
    if (ref < 0.9 * lambert_irradiance(light, x, {0, 1, 0}, lo.radiance)) ++penumbra;
    EXPECT_LE(std::fabs(e - ref), std::max(0.01 * ref, kT * sol.irradiance_stderr[v][0]) + 1e-9)
        << "at " << x[0] << ", " << x[2] << ": " << e << " against " << ref;
  }
  EXPECT_GT(umbra, 100);
  EXPECT_GT(penumbra, 10);
}

TEST_P(DirectRays, FurnaceDiscsCarryEveryBounceButTheFirst) {
  auto dir = test::scratch_dir("direct-furnace");
  FurnaceBox fb;  // side 2, Le 1, rho 0.5
  fb.res = 8;
  write_furnace_box((dir / "box.obj").string(), fb);
  const LoadResult lr = load_obj((dir / "box.obj").string());
  Options o = rays_options(GetParam());
  o.photons = 1000000;
  o.radius = 0.1;
  const Solution sol = solve(lr.scene, o);
  // Every photon segment after a bounce carries the emitted power per photon, pi Le 24 / N (grey
  // walls: roulette keeps it), so a disc's crossings are Poisson with mean E_ind A / phi.
  const double phi = M_PI * 24 / double(o.photons), e_direct = M_PI, e_indirect = M_PI * 0.5 / (1 - 0.5);
  test::PoissonCheck check;
  for (size_t v = 0; v < sol.mesh.size(); ++v) {
    check.add(double(sol.hits[v]), e_indirect * sol.disc_area[v] / phi);
    EXPECT_LE(std::fabs(sol.irradiance_direct[v][0] - e_direct), kT * sol.irradiance_stderr[v][0] + 1e-9);
  }
  check.finish(300);
}

TEST_P(DirectRays, SkyAndSunOverAnOpenFloor) {
  auto dir = test::scratch_dir("direct-sky");
  SquareOverFloor sq;
  write_square_over_floor((dir / "s.obj").string(), sq);
  const LoadResult lr = load_obj((dir / "s.obj").string());
  const double a = sq.square / 2, h = sq.height;
  const std::vector<P3> square{{-a, h, -a}, {a, h, -a}, {a, h, a}, {-a, h, a}};
  Options o = rays_options(GetParam());
  o.sky = {2.f, 2.f, 2.f};
  o.direct_samples = 256;
  const Solution sol = solve(lr.scene, o);
  double se2 = 0, ref2 = 0;
  for (size_t v = 0; v < sol.mesh.size(); ++v) {
    const P3 x = world(lr, sol, v);
    if (std::fabs(x[1]) > 1e-6) continue;
    const double ref = 2 * M_PI - lambert_irradiance(square, x, {0, 1, 0}, 2.0), e = sol.irradiance[v][0];
    // The square can fall between all N of a vertex's cosine samples (their spread is then zero):
    // N independent samples all miss a region of q of the cosine-weighted sky with probability
    // exp(-q N), under 1e-4 for q = 10 / N, so that much is allowed.
    EXPECT_LE(std::fabs(e - ref),
              std::max(kT * sol.irradiance_stderr[v][0], 10.0 / double(o.direct_samples) * 2 * M_PI))
        << "at " << x[0] << ", " << x[2];
    se2 += (e - ref) * (e - ref), ref2 += ref * ref;
  }
  // Visibility of the sky is a step function: 64 stratified cosine samples give about 1% RMS.
  EXPECT_LT(std::sqrt(se2 / ref2), 0.01);
  o.sky = {0.f, 0.f, 0.f};
  Sun sun;
  sun.direction = {0.5f, float(std::sqrt(3.0) / 2), 0.f};
  sun.irradiance = {3.f, 3.f, 3.f};
  o.sun = sun;
  const Solution lit = solve(lr.scene, o);
  const double shift = -h * std::tan(M_PI / 6), spread = h * std::tan(0.5 * 0.53 * M_PI / 180) + 1e-3;
  int umbra = 0;
  for (size_t v = 0; v < lit.mesh.size(); ++v) {
    const P3 x = world(lr, lit, v);
    if (std::fabs(x[1]) > 1e-6) continue;
    const double dx = std::fabs(x[0] - shift), dz = std::fabs(x[2]);
    if (dx < a - spread && dz < a - spread) {
      EXPECT_EQ(lit.irradiance[v][0], 0.0) << "umbra at " << x[0] << ", " << x[2];
      ++umbra;
    } else if (dx > a + spread || dz > a + spread) {
      // The cosine varies by 0.2% across the sun's cone; 64 stratified samples average it out.
      EXPECT_NEAR(lit.irradiance[v][0], 3.0 * std::sqrt(3.0) / 2, 5e-4 * 3.0) << "sunlit at " << x[0] << ", " << x[2];
    }
  }
  EXPECT_GT(umbra, 10);
}

INSTANTIATE_TEST_SUITE_P(CpuAndPocl, DirectRays, ::testing::Values("cpu", "pocl"),
                         [](const auto& info) { return info.param; });
