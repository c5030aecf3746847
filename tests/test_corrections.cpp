// Each correction matters: with it off the bias the paper describes (or the crease bias beyond
// it) shows; with it on the estimate is unbiased within the photon-count tolerance of
// tests/accuracy_check.h, at every vertex (edges and corners included). Also the photon map on
// the scenes where the paper compares it: small squares and a low occluder.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include <tpde/solution.h>
#include "accuracy_check.h"
#include "estimate/moment_fit.h"
#include "sphere_furnace_mean.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

// Gap of a furnace-box vertex (positions are relative to the box centre) to the walls, sorted.
std::array<float, 3> gaps(float3 p) {
  std::array<float, 3> g{1 - std::fabs(p.x), 1 - std::fabs(p.y), 1 - std::fabs(p.z)};
  std::sort(g.begin(), g.end());
  return g;
}

// Mean relative error of channel 0 over the vertices `pick` accepts.
template <class F>
double mean_bias(const Solution& s, double exact, F pick) {
  double sum = 0;
  int n = 0;
  for (size_t v = 0; v < s.mesh.size(); ++v)
    if (pick(v)) sum += s.irradiance[v][0] / exact - 1, ++n;
  EXPECT_GT(n, 0);
  return sum / std::max(n, 1);
}

const double kFurnace = 2 * M_PI;  // pi Le / (1 - rho) with Le = 1, rho = 0.5

// The wall's share of an edge vertex's light: the projected solid angle over pi of the face across
// the edge (Lambert's formula), averaged over the half of the vertex's disc inside the box. An
// infinite wall would give 1/2; the box's 2 x 2 faces give less, most near the corners.
double wall_share(const Solution& s, size_t v, double r) {
  const float3 p = s.mesh.pos[v], nf = s.mesh.nrm[v];
  const double x[3] = {p.x, p.y, p.z}, nv[3] = {nf.x, nf.y, nf.z};
  int a = 0;
  for (int k = 1; k < 3; ++k)
    if (std::fabs(nv[k]) > std::fabs(nv[a])) a = k;
  int b = -1;
  for (int k = 0; k < 3; ++k)
    if (k != a && 1 - std::fabs(x[k]) < 1e-4) b = k;
  const int c = 3 - a - b;
  const double side = x[b] > 0 ? 1 : -1;
  std::vector<P3> wall(4);
  const double corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  for (int i = 0; i < 4; ++i) wall[i][a] = corners[i][0], wall[i][b] = side, wall[i][c] = corners[i][1];
  P3 n{0, 0, 0};
  n[a] = nv[a] > 0 ? 1 : -1;
  // Midpoints of equal areas: 16 rings (in rho^2), 32 angles over the inner half.
  double sum = 0;
  const int NR = 16, NA = 32;
  for (int i = 0; i < NR; ++i)
    for (int j = 0; j < NA; ++j) {
      const double rho = r * std::sqrt((i + 0.5) / NR), t = M_PI * ((j + 0.5) / NA - 0.5);
      P3 q{x[0], x[1], x[2]};
      q[b] -= side * rho * std::cos(t);
      q[c] += rho * std::sin(t);
      sum += lambert_irradiance(wall, q, n, 1.0) / M_PI;
    }
  return sum / (NR * NA);
}

// The mean of E / 2 pi - 1 over the vertices `pick` accepts, held to the mean of the values
// `model(v)` expects within 5 standard errors of the photon count. model(v) gives {expected, q}:
// vertex v's E / 2 pi is its crossings' weights summed over lambda = 2 pi A / phi (a whole
// disc's expected count), so its variance is q / lambda with q = E[sum w^2] / lambda; the
// vertices' discs do not overlap, so their counts are independent.
template <class Pick, class Model>
void expect_mean_bias(const char* what, const Solution& s, double phi, Pick pick, Model model) {
  double got = 0, want = 0, var = 0;
  int n = 0;
  for (size_t v = 0; v < s.mesh.size(); ++v) {
    if (!pick(v)) continue;
    const auto [expected, q] = model(v);
    got += s.irradiance[v][0] / kFurnace - 1, want += expected, var += q * phi / (kFurnace * s.disc_area[v]), ++n;
  }
  ASSERT_GT(n, 0) << what;
  const double sigma = std::sqrt(var) / n;
  std::printf("%s: mean bias %+.4f, expected %+.4f, sigma %.4f (%d vertices)\n", what, got / n, want / n, sigma, n);
  EXPECT_NEAR(got / n, want / n, 5 * sigma) << what;
}

}  // namespace

class ClosedBox : public ::testing::TestWithParam<bool> {};

TEST_P(ClosedBox, UnbiasedAtEveryVertexWithCorrectionsAndBiasedWithout) {
  auto dir = test::scratch_dir("box");
  FurnaceBox fb;
  fb.six_meshes = GetParam();
  fb.res = 10;
  write_furnace_box((dir / "box.obj").string(), fb);
  const uint64_t N = 1000000;
  const float r = 0.1f;
  const double phi = M_PI * 24 / double(N);  // pi Le * area / N, every segment alike
  Solution on = test::solve_obj((dir / "box.obj").string(), N, r);
  test::PoissonCheck check;
  for (size_t v = 0; v < on.mesh.size(); ++v) check.add(double(on.hits[v]), kFurnace * on.disc_area[v] / phi);
  check.finish(400);
  EXPECT_GT(on.stats.clipped_vertices, 0u);
  // E itself, not only the crossings: the boundary factors and the local-linear fit of clipped
  // discs are in it. A whole disc's E is a Poisson count of mean lambda = 2 pi A / phi times
  // phi / A, so sigma = 2 pi / sqrt(lambda); the fit's variance is at most kMaxFitVariance times
  // the plain estimate's, and a crossing's boundary factor is at most 4.
  double z_whole = 0, z_clipped = 0, peak = 0, lambda_min = 1e300, z_high = 0;
  for (size_t v = 0; v < on.mesh.size(); ++v) {
    const double a = on.disc_area[v], lambda = kFurnace * a / phi, sigma = kFurnace / std::sqrt(lambda);
    const double z = std::fabs(on.irradiance[v][0] - kFurnace) / sigma;
    const bool whole = a >= 0.999 * M_PI * r * r;
    (whole ? z_whole : z_clipped) = std::max(whole ? z_whole : z_clipped, z);
    peak = std::max(peak, on.irradiance[v][0]);
    lambda_min = std::min(lambda_min, lambda);
    z_high = std::max(z_high, (on.irradiance[v][0] - kFurnace) / on.irradiance_stderr[v][0]);
  }
  std::printf(
      "furnace E: max |z| %.2f at whole discs, %.2f at clipped ones (sigma from the photon count); peak %.4f = "
      "2 pi (1 + %.2f / sqrt(lambda_min = %.0f))\n",
      z_whole, z_clipped, peak, (peak / kFurnace - 1) * std::sqrt(lambda_min), lambda_min);
  EXPECT_LE(z_whole, 5.0);
  EXPECT_LE(z_clipped, 5.0 * std::sqrt(kMaxFitVariance));
  // No vertex above six of its own standard errors (the fit's included: sqrt(kappa) times a whole
  // disc's at a clipped one); a boundary factor of 1000 or a fit row gone wrong would put some far
  // above.
  EXPECT_LE(z_high, 6.0) << "peak " << peak;

  auto edge = [&](const Solution& s) {
    return [&s](size_t v) {
      auto g = gaps(s.mesh.pos[v]);
      return g[1] < 1e-4f && g[2] > 0.15f;
    };
  };
  auto corner = [&](const Solution& s) { return [&s](size_t v) { return gaps(s.mesh.pos[v])[2] < 1e-4f; }; };
  // Without any correction, half of an edge disc and three quarters of a corner disc are hidden:
  // only the visible part's crossings count, each of weight 1.
  Solution off = test::solve_obj((dir / "box.obj").string(), N, r,
                                 [](Options& o) { o.crease_fix = o.concave_fix = o.boundary_fix = false; });
  expect_mean_bias("no corrections, edges", off, phi, edge(off), [](size_t) { return std::pair{-0.5, 0.5}; });
  expect_mean_bias("no corrections, corners", off, phi, corner(off), [](size_t) { return std::pair{-0.75, 0.25}; });
  // The paper's corrections at an edge, m the wall's share (wall_share) of the light on the disc's
  // inner half. 3.6.2 weighs the crossings of photons from the wall by 2 (they reach only the inner
  // half), the others by 1: the inner half reads (1 - m + 2 m) / 2. 3.6.1 carries the photons that
  // land on the wall from inside on through it to the outer half, which reads what the wall
  // lights in its mirror image: m / 2. So E / 2 pi is 1/2 + m with both (one mesh) and (1 + m) / 2
  // with either alone (six meshes: 3.6.1 follows a photon only past its own mesh); the 2 x 2 walls
  // leave m under 1/2 (0.476), so even both read 2.4% low. The mean squared weights q are
  // 1/2 + 2 m, (1 + 3 m) / 2 and (1 + m) / 2.
  std::vector<double> m(on.mesh.size(), 0.0);
  for (size_t v = 0; v < on.mesh.size(); ++v)
    if (edge(on)(v)) m[v] = wall_share(on, v, r);
  Solution paper = test::solve_obj((dir / "box.obj").string(), N, r, [](Options& o) { o.crease_fix = false; });
  ASSERT_EQ(paper.mesh.size(), on.mesh.size());
  if (fb.six_meshes) {
    expect_mean_bias("3.6.2 between meshes, edges", paper, phi, edge(paper), [&](size_t v) {
      return std::pair{(m[v] - 1) / 2, (1 + 3 * m[v]) / 2};
    });
  } else {
    expect_mean_bias("3.6.1 and 3.6.2, edges", paper, phi, edge(paper), [&](size_t v) {
      return std::pair{m[v] - 0.5, 0.5 + 2 * m[v]};
    });
    EXPECT_LT(mean_bias(paper, kFurnace, corner(paper)), -0.15);
    // 3.6.1 alone: photons leaving the wall next to an edge cannot reach the part of the floor's
    // disc below the wall's plane, yet are divided by the whole disc (the paper's figure 13).
    Solution concave =
        test::solve_obj((dir / "box.obj").string(), N, r, [](Options& o) { o.crease_fix = o.boundary_fix = false; });
    expect_mean_bias("3.6.1 alone, edges", concave, phi, edge(concave), [&](size_t v) {
      return std::pair{(m[v] - 1) / 2, (1 + m[v]) / 2};
    });
  }
}

INSTANTIATE_TEST_SUITE_P(OneOrSixMeshes, ClosedBox, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "six_meshes" : "one_mesh"; });

TEST(Corrections, LShapedRoomWithAConvexEdgeIsUnbiasedEverywhere) {
  auto dir = test::scratch_dir("lroom");
  LRoom L;
  L.many_meshes = true;
  L.res = 8;
  write_l_room((dir / "l.obj").string(), L);
  const uint64_t N = 1000000;
  const double phi = M_PI * (3 + 3 + 8) / double(N);  // floor, ceiling, 8 unit-high wall lengths
  Solution s = test::solve_obj((dir / "l.obj").string(), N, 0.08f);
  test::PoissonCheck check;
  for (size_t v = 0; v < s.mesh.size(); ++v) check.add(double(s.hits[v]), kFurnace * s.disc_area[v] / phi);
  check.finish(400);
}

TEST(Corrections, ConcaveMeshNeedsTheConcaveCorrection) {
  // Inside a sphere every surface point lies above the tangent plane of every other: without
  // 3.6.1 no photon reaches a disc before landing on the sphere.
  auto dir = test::scratch_dir("sphere");
  write_sphere_furnace((dir / "s.obj").string(), SphereFurnace{});
  const uint64_t N = 200000;
  Solution plain =
      test::solve_obj((dir / "s.obj").string(), N, 0.15f, [](Options& o) { o.concave_fix = o.boundary_fix = false; });
  EXPECT_LT(mean_bias(plain, kFurnace, [](size_t) { return true; }), -0.9);
  // With it: what a disc tangent to the sphere measures (-1.66% at r = 0.15: it lies outside the
  // sphere, which it sees through a cone a little narrower than the hemisphere), within 5
  // standard errors of the photon count plus the facets' allowance.
  Solution fixed = test::solve_obj((dir / "s.obj").string(), N, 0.15f);
  const test::SphereMean m = test::sphere_furnace_mean(fixed, N);
  std::printf("sphere at r = 0.15: mean E %+.4f of exact, expected %+.4f, sigma %.4f\n", m.got - 1, m.expected - 1,
              m.sigma);
  EXPECT_NEAR(m.got, m.expected, 5 * m.sigma + test::kSphereFacetAllowance);
}

TEST(PhotonMap, SmallSquaresAreRightWithPathsAndDarkWithImpacts) {
  auto dir = test::scratch_dir("squares");
  SmallSquares sq;  // 4 cm squares, the disc (r = 4 cm) larger than a square
  write_small_squares((dir / "sq.obj").string(), sq);
  const uint64_t N = 1000000;
  const float r = 0.04f;
  const double phi = M_PI * sq.radiance / double(N);
  const std::vector<P3> light{{-0.5, 1, -0.5}, {-0.5, 1, 0.5}, {0.5, 1, 0.5}, {0.5, 1, -0.5}};
  LoadResult lr = load_obj((dir / "sq.obj").string());
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.device = DeviceSpec::parse("cpu");
  o.photons = N;
  o.radius = r;
  Solution tp = solve(lr.scene, o);
  o.estimator = EstimatorKind::PhotonMap;
  Solution pm = solve(lr.scene, o);
  test::PoissonCheck check;
  double pm_ratio = 0;
  int n = 0;
  for (size_t v = 0; v < tp.mesh.size(); ++v) {
    P3 x{tp.mesh.pos[v].x + lr.scene.offset[0], tp.mesh.pos[v].y + lr.scene.offset[1],
         tp.mesh.pos[v].z + lr.scene.offset[2]};
    if (x[1] > 0.5) continue;
    // The disc is flat and larger than the square, so it measures the mean of Lambert over it;
    // E varies by under 0.1% across 4 cm here, so the centre value stands for the mean.
    double ref = lambert_irradiance(light, x, {0, 1, 0}, sq.radiance);
    check.add(double(tp.hits[v]), ref * tp.disc_area[v] / phi);
    pm_ratio += pm.irradiance[v][0] / ref, ++n;
  }
  check.finish(100);
  // Impacts only land on the square (its area / the disc's ~ 0.3): the photon map reads far low.
  EXPECT_LT(pm_ratio / n, 0.5);
}

TEST(PhotonMap, LowOccluderUmbraStaysDarkWithPathsNotWithImpacts) {
  auto dir = test::scratch_dir("occluder");
  LowOccluder lo;  // a 0.6 square 1 cm above the floor; r = 3 cm
  write_low_occluder((dir / "oc.obj").string(), lo);
  LoadResult lr = load_obj((dir / "oc.obj").string());
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.device = DeviceSpec::parse("cpu");
  o.photons = 500000;
  o.radius = 0.03f;
  Solution tp = solve(lr.scene, o);
  o.estimator = EstimatorKind::PhotonMap;
  Solution pm = solve(lr.scene, o);
  int umbra = 0;
  uint64_t tp_hits = 0, pm_hits = 0;
  for (size_t v = 0; v < tp.mesh.size(); ++v) {
    P3 x{tp.mesh.pos[v].x + lr.scene.offset[0], tp.mesh.pos[v].y + lr.scene.offset[1],
         tp.mesh.pos[v].z + lr.scene.offset[2]};
    if (std::fabs(x[1]) > 1e-4 || tp.mesh.nrm[v].y < 0.99f) continue;
    if (std::fabs(x[0]) < 0.2 && std::fabs(x[2]) < 0.2) {
      ASSERT_EQ(low_occluder_irradiance(lo, x[0], x[2]), 0.0);
      ++umbra;
      tp_hits += tp.hits[v];
      pm_hits += pm.hits[v];
    }
  }
  ASSERT_GT(umbra, 10);
  EXPECT_EQ(tp_hits, 0u) << "no photon path reaches the umbra";
  EXPECT_GT(pm_hits, 1000u) << "the photon map counts the occluder's impacts";
}
