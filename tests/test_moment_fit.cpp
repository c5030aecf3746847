// The local-linear (moment) estimate at creases (host/estimate/moment_fit.h): the fit's row in
// closed form, and on a scene whose irradiance changes steeply across a crease (a light beside a
// black wall over a black floor: Lambert's formula is exact on both) the vertices on the crease
// read the irradiance at the vertex, where the plain estimate reads the mean over the half disc.
//
// Tolerance from photon counts: every segment carries the same power phi, and a half disc's fit
// is a = (phi / r^2) sum_i h(q_i) with h(q) = c0 + cu qu / r + cv qv / r, so its variance over the
// Poisson crossings is phi E (A c0) / A = E^2 kappa / lambda, lambda = E A / phi the expected
// crossings, kappa = 1 / (1 - 64 / (9 pi^2)) = 3.578 for a half disc (the fit's variance factor).
// Each crease vertex must lie within 5 sigma of E at the vertex, and the mean standardised error
// within 5 / sqrt(n) of zero. The scene is chosen so that the second-order term the fit leaves
// is small (under 0.35 sigma at a vertex, about 0.1 sigma on average) while the plain estimate's
// bias is 1.6 to 4.3 sigma at a vertex: the test has the power to see the bias, and the fit must
// remove it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <tpde/solution.h>
#include "estimate/moment_fit.h"
#include "estimate_vertex.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

const double kHalfDiscKappa = 1 / (1 - 64 / (9 * M_PI * M_PI));

// Radii of a disc of radius r whose sectors with mid-line angle in [lo, hi) are free (others
// blocked at 1e-3 r), the sectors taken in tp_sector's order.
std::vector<float> region(float r, bool (*free)(double angle)) {
  std::vector<float> rho(TP_SECTORS);
  for (int k = 0; k < TP_SECTORS; ++k) {
    // The mid-line of sector k, from the point half way through its pseudo-angle range.
    const double p = 4.0 * (k + 0.5) / TP_SECTORS;
    double x, y;
    if (p <= 1)
      x = 1 - p, y = p;
    else if (p <= 2)
      x = -(p - 1), y = 2 - p;
    else if (p <= 3)
      x = -(3 - p), y = -(p - 2);
    else
      x = p - 3, y = -(4 - p);
    rho[size_t(k)] = free(std::atan2(y, x)) ? r : 1e-3f * r;
  }
  return rho;
}

}  // namespace

TEST(MomentFit, RowsInClosedForm) {
  const float r = 0.3f;
  // A whole disc: the plain estimate, 1 / pi, no gradient term.
  auto whole = moment_fit_row(std::vector<float>(TP_SECTORS, r), r);
  EXPECT_NEAR(whole[0], 1 / M_PI, 1e-12);
  EXPECT_NEAR(whole[1], 0, 1e-12);
  EXPECT_NEAR(whole[2], 0, 1e-12);
  // Half a disc (u >= 0): A = pi/2, m = (2/3, 0), S = diag(pi/8, pi/8), so
  // c0 = 1 / (A - m^2 / Suu) and cu = -(m / Suu) c0. The slivers of radius 1e-3 r left in the
  // blocked half add 1e-6 of the area, which 1 / (A - m^2 / Suu) amplifies about 4 times: 1e-5
  // relative.
  auto half = moment_fit_row(region(r, [](double a) { return std::cos(a) > 0; }), r);
  const double c0 = 1 / (M_PI / 2 - (4.0 / 9) / (M_PI / 8));
  const double cu = -(2.0 / 3) / (M_PI / 8) * c0;
  EXPECT_NEAR(half[0], c0, 1e-5 * c0);
  EXPECT_NEAR(half[1], cu, 1e-5 * std::fabs(cu));
  EXPECT_NEAR(half[2], 0, 1e-5 * std::fabs(cu));
  EXPECT_NEAR(fit_variance_factor(half, M_PI / 2), kHalfDiscKappa, 1e-4);
  // The same half turned a quarter (v >= 0): the row turns with it.
  auto turned = moment_fit_row(region(r, [](double a) { return std::sin(a) > 0; }), r);
  EXPECT_NEAR(turned[0], half[0], 1e-5 * c0);
  EXPECT_NEAR(turned[1], 0, 1e-5 * std::fabs(cu));
  EXPECT_NEAR(turned[2], half[1], 1e-5 * std::fabs(cu));
  // A quarter (a corner): the fit still holds, at a larger variance.
  auto quarter = moment_fit_row(region(r, [](double a) { return std::cos(a) > 0 && std::sin(a) > 0; }), r);
  EXPECT_GT(quarter[0], 0);
  EXPECT_NEAR(fit_variance_factor(quarter, M_PI / 4), 8.37, 0.01);
  // Nothing free: no fit (the side keeps the plain estimate, E = 0).
  auto none = moment_fit_row(std::vector<float>(TP_SECTORS, 0.f), r);
  EXPECT_EQ(none[0], 0);
}

namespace {

struct CreaseResult {
  double mean_z = 0;  // mean standardised error against E at the vertex
  int n = 0;
  int outliers = 0;  // vertices beyond 5 sigma
};

// The floor's and the wall's vertices on their crease (away from the open ends), against
// Lambert's formula at the vertex, sigma as in the header.
CreaseResult crease_errors(const Solution& s, const LoadResult& lr, const LightBesideWall& p, uint64_t N, float r) {
  const std::vector<P3> light = light_beside_wall_polygon(p);
  const double phi = M_PI * p.radiance * p.light_size * p.light_size / double(N);
  const double F = p.floor_size / 2;
  CreaseResult out;
  double sum_z = 0;
  for (size_t v = 0; v < s.mesh.size(); ++v) {
    const P3 x{s.mesh.pos[v].x + lr.scene.offset[0], s.mesh.pos[v].y + lr.scene.offset[1],
               s.mesh.pos[v].z + lr.scene.offset[2]};
    const float3 n = s.mesh.nrm[v];
    const bool floor = n.y > 0.99f && std::fabs(x[0] + F) < 1e-5 && std::fabs(x[1]) < 1e-5;
    const bool wall = n.x > 0.99f && std::fabs(x[0] + F) < 1e-5 && std::fabs(x[1]) < 1e-5;
    if (!(floor || wall) || std::fabs(x[2]) > 0.95 * F) continue;
    const double e = lambert_irradiance(light, x, {double(n.x), double(n.y), double(n.z)}, p.radiance);
    const double lambda = e * (M_PI / 2) * r * r / phi;
    const double sigma = e * std::sqrt(kHalfDiscKappa / lambda);
    const double z = (s.irradiance[v][0] - e) / sigma;
    out.outliers += std::fabs(z) > 5;
    sum_z += z;
    ++out.n;
  }
  out.mean_z = out.n ? sum_z / out.n : 0;
  return out;
}

}  // namespace

TEST(MomentFit, CreaseVerticesReadTheIrradianceAtTheVertex) {
  auto dir = test::scratch_dir("crease-fit");
  LightBesideWall p;  // floor 2 x 2, wall at x = -1, light 0.5 at height 0.5 centred at x = -0.5
  const std::string obj = (dir / "scene.obj").string();
  write_light_beside_wall(obj, p);
  const LoadResult lr = load_obj(obj);
  const uint64_t N = 4000000;
  const float r = 0.06f;
  const Solution fit = test::solve_obj(obj, N, r, [](Options& o) { o.moment_fit = true; });
  const CreaseResult f = crease_errors(fit, lr, p, N, r);
  ASSERT_EQ(f.n, 38) << "19 vertices on the crease of the floor and 19 of the wall";
  EXPECT_EQ(f.outliers, 0);
  EXPECT_LT(std::fabs(f.mean_z), 5 / std::sqrt(double(f.n))) << "mean standardised error " << f.mean_z;
  EXPECT_GE(fit.stats.fitted_vertices, 38u);
  std::printf("crease vertices: mean standardised error %+.2f with the fit", f.mean_z);
  // The plain estimate on the same crossings: the mean over the half disc, biased high.
  const Solution plain = test::solve_obj(obj, N, r, [](Options& o) { o.moment_fit = false; });
  const CreaseResult m = crease_errors(plain, lr, p, N, r);
  EXPECT_GT(m.mean_z, 5 / std::sqrt(double(m.n))) << "mean standardised error " << m.mean_z;
  EXPECT_EQ(plain.stats.fitted_vertices, 0u);
  std::printf(", %+.2f without (n = %d, bound %.2f)\n", m.mean_z, m.n, 5 / std::sqrt(double(m.n)));
  // Vertices off the crease have whole discs: the fit changes nothing there.
  for (size_t v = 0; v < fit.mesh.size(); ++v) {
    if (fit.disc_area[v] == float(M_PI) * r * r) {
      EXPECT_EQ(fit.irradiance[v][0], plain.irradiance[v][0]);
    }
  }
}
