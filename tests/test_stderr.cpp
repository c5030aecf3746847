// The per-vertex standard errors are honest: on scenes with exact answers (and no smoothing bias:
// the furnace, and the light over a black floor against Lambert's formula averaged over the disc),
// about 68.27% of the vertices lie within 1 sigma of the exact answer and 95.45% within 2 sigma,
// and the mean squared standardised error is 1. For independent photons (--sampler random) the
// bars come from the sums of squares; for Sobol photons, whose error is smaller, from the spread
// between independently scrambled passes (solve/replicate_error.h).
//
// Tolerances: the discs do not overlap, so the vertices' errors are independent and the number
// within k sigma is binomial(n, p_k): its fraction must lie within 4 sqrt(p_k (1 - p_k) / n) of
// p_k, plus 0.5 / sqrt(lambda_min) for the discreteness of Poisson counts of mean lambda (the
// probability of a count at the boundary is about 0.24 / sqrt(lambda) at each end). The mean of z^2
// over n vertices has standard deviation sqrt(2 / n): within 4 of those of 1. Sobol's bars are
// estimated with nu degrees of freedom (K - 1 per pooled vertex), whose Student t lies within k
// sigma less often than a normal, by about k phi(k) (k^2 + 1) / (4 nu), and whose z^2 has mean
// nu / (nu - 2): both allowed for.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include <tpde/solution.h>
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

void random_photons(Options& o) { o.sampler = Sampler::Random; }
void sobol_photons(Options& o) { o.sampler = Sampler::Sobol; }

struct Honesty {
  int n = 0, within1 = 0, within2 = 0;
  double sum_z2 = 0, lambda_min = 1e300;
  // One vertex side: estimate e, its standard error, the exact answer, and its expected count.
  void add(double e, double sigma, double exact, double lambda) {
    ASSERT_GT(sigma, 0.0);
    const double z = (e - exact) / sigma;
    within1 += std::fabs(z) <= 1;
    within2 += std::fabs(z) <= 2;
    sum_z2 += z * z;
    lambda_min = std::min(lambda_min, lambda);
    ++n;
  }
  // nu: the degrees of freedom of the bars (0: known exactly).
  void finish(int min_n, double nu = 0) {
    ASSERT_GE(n, min_n);
    const double discrete = 0.5 / std::sqrt(lambda_min);
    for (auto [k, p, in] : {std::tuple{1.0, 0.682689, within1}, std::tuple{2.0, 0.954500, within2}}) {
      const double student = nu > 0 ? k * std::exp(-k * k / 2) / std::sqrt(2 * M_PI) * (k * k + 1) / (4 * nu) : 0;
      const double frac = double(in) / n, tol = 4 * std::sqrt(p * (1 - p) / n) + discrete + student;
      EXPECT_NEAR(frac, p - student / 2, tol) << in << " of " << n << " vertices within " << k << " sigma";
    }
    const double mean_z2 = nu > 2 ? nu / (nu - 2) : 1.0;
    EXPECT_NEAR(sum_z2 / n, mean_z2, 4 * std::sqrt(2.0 / n) * mean_z2) << "mean squared standardised error";
  }
};

}  // namespace

TEST(StandardError, FurnaceEveryVertexIsHonest) {
  auto dir = test::scratch_dir("stderr-furnace");
  FurnaceBox fb;  // side 2, 8 x 8 quads per wall: vertices 0.25 apart, discs of radius 0.1 apart
  fb.six_meshes = true;
  write_furnace_box((dir / "box.obj").string(), fb);
  const uint64_t photons = 1000000;
  const float r = 0.1f;
  const Solution sol = test::solve_obj((dir / "box.obj").string(), photons, r, random_photons);
  const double exact = M_PI * fb.radiance / (1 - fb.reflectance);
  const double phi = M_PI * fb.radiance * 6 * fb.size * fb.size / double(photons);
  Honesty h;
  for (size_t v = 0; v < sol.mesh.size(); ++v) {
    const double e = sol.irradiance[v][0], sigma = sol.irradiance_stderr[v][0];
    h.add(e, sigma, exact, exact * sol.disc_area[v] / phi);
    EXPECT_EQ(sol.irradiance_stderr[v][1], sigma);  // grey: one channel, copied
    EXPECT_EQ(sol.irradiance_stderr_back[v][0], 0.0) << "no back side estimated";
    // Where no correction changes a weight (the disc inside one wall), every crossing carries the
    // same power: sigma = (E / K) sqrt(K (1 - K / N)) exactly.
    const float3 p = sol.mesh.pos[v];
    float g[3] = {1 - std::fabs(p.x), 1 - std::fabs(p.y), 1 - std::fabs(p.z)};
    std::sort(g, g + 3);
    if (g[1] > r * 1.01f) {
      const double k = double(sol.hits[v]);
      EXPECT_NEAR(sigma, e / k * std::sqrt(k * (1 - k / double(photons))), 1e-5 * sigma) << "vertex " << v;
    }
  }
  h.finish(400);
  EXPECT_GT(sol.stats.error_sides, 400u);
  EXPECT_GT(sol.stats.error_rms, 0.0);
  EXPECT_LE(sol.stats.error_p50, sol.stats.error_p90);
  EXPECT_LE(sol.stats.error_p99, sol.stats.error_max);
}

namespace {

// The light over a black floor (2 x 2 in 16 x 16 quads: vertices 0.125 apart, discs of radius
// 0.05) at 1 M photons, its floor vertices against Lambert's formula averaged over the disc.
Honesty light_over_floor(const std::string& name, void (*sampler)(Options&)) {
  auto dir = test::scratch_dir(name);
  LightOverFloor lf;
  write_light_over_floor((dir / "lf.obj").string(), lf);
  LoadResult lr = load_obj((dir / "lf.obj").string());
  const uint64_t photons = 1000000;
  const float r = 0.05f;
  const Solution sol = test::solve_obj((dir / "lf.obj").string(), photons, r, sampler);
  const double a = lf.light_size / 2, L = lf.radiance;
  const std::vector<P3> light{{-a, lf.height, -a}, {-a, lf.height, a}, {a, lf.height, a}, {a, lf.height, -a}};
  const double phi = M_PI * L * lf.light_size * lf.light_size / double(photons);
  Honesty h;
  for (size_t v = 0; v < sol.mesh.size(); ++v) {
    const P3 x{sol.mesh.pos[v].x + lr.scene.offset[0], sol.mesh.pos[v].y + lr.scene.offset[1],
               sol.mesh.pos[v].z + lr.scene.offset[2]};
    if (std::fabs(x[1]) > 1e-6) continue;  // the light's own vertices
    const double ref = lambert_floor_disc_average(light, x, r, L);
    h.add(sol.irradiance[v][0], sol.irradiance_stderr[v][0], ref, ref * sol.disc_area[v] / phi);
  }
  return h;
}

}  // namespace

TEST(StandardError, LightOverBlackFloorIsHonestAgainstTheDiscAverage) {
  light_over_floor("stderr-lambert", random_photons).finish(289);
}

// Sobol photons: the bars come from K = 4 independently scrambled passes, pooled over each vertex
// and its neighbours within two edges (at least 6 on these grids, corners included): at least
// 3 x 6 = 18 degrees of freedom.
TEST(StandardError, FurnaceIsHonestUnderSobol) {
  auto dir = test::scratch_dir("stderr-furnace-sobol");
  FurnaceBox fb;
  fb.six_meshes = true;
  write_furnace_box((dir / "box.obj").string(), fb);
  const uint64_t photons = 1000000;
  const Solution sol = test::solve_obj((dir / "box.obj").string(), photons, 0.1f, sobol_photons);
  ASSERT_EQ(sol.stats.passes, 4u);
  const double exact = M_PI * fb.radiance / (1 - fb.reflectance);
  const double phi = M_PI * fb.radiance * 6 * fb.size * fb.size / double(photons);
  Honesty h;
  for (size_t v = 0; v < sol.mesh.size(); ++v)
    h.add(sol.irradiance[v][0], sol.irradiance_stderr[v][0], exact, exact * sol.disc_area[v] / phi);
  h.finish(400, 18);
}

TEST(StandardError, LightOverBlackFloorIsHonestUnderSobol) {
  light_over_floor("stderr-lambert-sobol", sobol_photons).finish(289, 18);
}

// A side no photon crosses reads 0, and its bar is the light it could hold unseen: 1.15 crossings
// (the one-sided 68.3% Poisson bound of a count of 0), each of the run's mean weight. Over a black
// floor every crossing carries the same power phi, so the bar is exactly 1.15 phi / A. Without it
// the bar was 0, and a dim corner of Sibenik no photon reached lay infinitely many bars from its
// reference.
TEST(StandardError, ASideNoPhotonCrossesHasTheBarOfTheLightItCouldHoldUnseen) {
  auto dir = test::scratch_dir("stderr-unseen");
  LightOverFloor lf;
  write_light_over_floor((dir / "lf.obj").string(), lf);
  LoadResult lr = load_obj((dir / "lf.obj").string());
  const uint64_t photons = 3000;
  const Solution sol = test::solve_obj((dir / "lf.obj").string(), photons, 0.05f, random_photons);
  const double phi = M_PI * lf.radiance * lf.light_size * lf.light_size / double(photons);
  size_t unseen = 0, seen = 0;
  for (size_t v = 0; v < sol.mesh.size(); ++v) {
    if (std::fabs(sol.mesh.pos[v].y + lr.scene.offset[1]) > 1e-6) continue;  // the light's own vertices
    if (sol.hits[v] > 0) {
      ++seen;
      EXPECT_NEAR(sol.irradiance[v][0], double(sol.hits[v]) * phi / sol.disc_area[v], 1e-4 * sol.irradiance[v][0]);
      continue;
    }
    ++unseen;
    EXPECT_EQ(sol.irradiance[v][0], 0.0);
    EXPECT_NEAR(sol.irradiance_stderr[v][0], 1.15 * phi / sol.disc_area[v], 1e-4 * phi / sol.disc_area[v]);
  }
  EXPECT_GT(unseen, 20u);
  EXPECT_GT(seen, 20u);
}
