// The discs' smoothing bias (solve/smoothing_bias.h) against exact answers: on a grid whose field
// is a quadratic, the fit is exact and the bias is (r^2 / 8) Laplacian(E); on a flat field of
// known noise it is shrunk to 0 but where its noise allows; and on the light over a black floor it
// matches the difference between Lambert's formula averaged over the disc and at the vertex.
#include <gtest/gtest.h>

#include <cmath>

#include <tpde/solution.h>
#include "common/rng.h"
#include "solve/smoothing_bias.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

// An n x n grid of spacing h on the plane z = 0, facing +z.
SampleMesh grid(int n, float h) {
  SampleMesh m;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.pos.push_back({(i - n / 2) * h, (j - n / 2) * h, 0.f});
      m.nrm.push_back({0.f, 0.f, 1.f});
      m.mesh.push_back(0), m.material.push_back(0);
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const uint32_t a = uint32_t(j * n + i), b = a + 1, c = a + uint32_t(n), d = c + 1;
      m.tris.push_back({a, b, d}), m.tris.push_back({a, d, c});
    }
  return m;
}

}  // namespace

TEST(SmoothingBias, AQuadraticFieldGivesItsLaplacian) {
  const SampleMesh m = grid(15, 0.05f);
  const float r = 0.08f;
  const double curv = 3.0;  // E = 2 + x - 0.5 y + curv (x^2 + y^2): Laplacian 4 curv
  std::vector<std::array<double, 3>> e(m.size()), zero(m.size(), {0, 0, 0});
  for (size_t v = 0; v < m.size(); ++v) {
    const double x = m.pos[v].x, y = m.pos[v].y, f = 2 + x - 0.5 * y + curv * (x * x + y * y);
    e[v] = {f, 2 * f, 0.5 * f};
  }
  const SideBias b = smoothing_bias(m, two_rings(m), std::vector<float>(m.size(), r), {}, e, zero, zero, zero);
  const double expected = double(r) * r / 8 * 4 * curv;
  for (size_t v = 0; v < m.size(); ++v) {
    ASSERT_NEAR(b.front[v][0], expected, 1e-6 * expected) << "vertex " << v;
    ASSERT_NEAR(b.front[v][1], 2 * expected, 2e-6 * expected) << "vertex " << v;
    EXPECT_EQ(b.back[v][0], 0.0);  // one-sided: no back
  }
}

// A flat field with noise sigma: the raw fit's bias has a standard deviation s of its own, and
// the shrinkage keeps b only where b^2 > s^2, shrunk by s^2 / b: what is left has an RMS well
// under sigma (a raw Laplacian would read about 1.3 sigma here), and no sign.
TEST(SmoothingBias, ANoisyFlatFieldReadsLittleBias) {
  const SampleMesh m = grid(41, 0.05f);
  const float r = 0.08f;
  const double sigma = 0.1;
  Rng rng(7, 0);
  std::vector<std::array<double, 3>> e(m.size()), se(m.size(), {sigma, sigma, sigma}), zero(m.size(), {0, 0, 0});
  for (auto& x : e) {
    const double g = std::sqrt(-2 * std::log(1 - double(rng.next_float()))) * std::cos(2 * M_PI * rng.next_float());
    x = {1 + sigma * g, 1 + sigma * g, 1 + sigma * g};
  }
  const SideBias b = smoothing_bias(m, two_rings(m), std::vector<float>(m.size(), r), {}, e, zero, se, zero);
  double sq = 0, sum = 0;
  for (const auto& x : b.front) sq += x[0] * x[0], sum += x[0];
  const double n = double(m.size());
  EXPECT_LT(std::sqrt(sq / n), 0.5 * sigma);
  EXPECT_LT(std::fabs(sum / n), 4 * std::sqrt(sq / n) / std::sqrt(n) + 1e-12);
}

// The light over a black floor at a wide disc: the estimate reads Lambert's formula averaged over
// the disc, which under the light is below the formula at the vertex; the reported bias follows
// that difference. The sums over the floor's interior vertices agree within a twentieth (measured:
// 0.1%; the fit sees the field at the scale of two grid steps, not of the disc, and the fourth-order
// term is left out).
TEST(SmoothingBias, FollowsTheDiscAverageOverALightedFloor) {
  auto dir = test::scratch_dir("bias-lambert");
  LightOverFloor lf;
  lf.res = 32;
  write_light_over_floor((dir / "lf.obj").string(), lf);
  LoadResult lr = load_obj((dir / "lf.obj").string());
  const float r = 0.15f;
  const Solution sol = test::solve_obj((dir / "lf.obj").string(), 4000000, r);
  const double L = lf.radiance;
  const std::vector<P3> light = light_over_floor_polygon(lf);
  double est = 0, truth = 0;
  int n = 0;
  for (size_t v = 0; v < sol.mesh.size(); ++v) {
    const P3 x{sol.mesh.pos[v].x + lr.scene.offset[0], sol.mesh.pos[v].y + lr.scene.offset[1],
               sol.mesh.pos[v].z + lr.scene.offset[2]};
    if (std::fabs(x[1]) > 1e-6 || std::fabs(x[0]) > 0.6 || std::fabs(x[2]) > 0.6) continue;
    est += sol.irradiance_bias[v][0];
    truth += lambert_floor_disc_average(light, x, r, L) - lambert_irradiance(light, x, {0, 1, 0}, L);
    ++n;
  }
  ASSERT_GT(n, 100);
  ASSERT_LT(truth, 0.0);
  EXPECT_NEAR(est, truth, 0.05 * std::fabs(truth)) << n << " vertices";
}

// With --direct rays the discs carry only the light after a bounce, and over a black floor there
// is none: the bias, the curvature of the discs' part, is 0 at every vertex, though the direct
// light under the lamp curves as the test above measures (fitting the total would read it).
TEST(SmoothingBias, IsNoneWhereTheShadowRaysCarryAllTheLight) {
  auto dir = test::scratch_dir("bias-rays");
  LightOverFloor lf;
  lf.res = 32;
  write_light_over_floor((dir / "lf.obj").string(), lf);
  const Solution sol =
      test::solve_obj((dir / "lf.obj").string(), 100000, 0.15f, [](Options& o) { o.direct = Direct::Rays; });
  ASSERT_EQ(sol.irradiance_bias.size(), sol.mesh.size());
  double lit = 0;
  for (size_t v = 0; v < sol.mesh.size(); ++v) {
    EXPECT_EQ(sol.hits[v], 0u);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(sol.irradiance_bias[v][c], 0.0) << "vertex " << v;
    lit += sol.irradiance[v][0] > 0;
  }
  EXPECT_GT(lit, 0.9 * double(sol.mesh.size()));
}
