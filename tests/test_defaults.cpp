// The defaults under test: the library's Options are tpde-cl's defaults (but the two the CLI adds
// on purpose), and at tpde-cl's defaults (the sphere rule's radius, --refine auto, --direct rays)
// the exact scenes read their closed forms at every vertex, the refinement's included, within
// tolerances derived from the noise.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <tpde/solution.h>

#include "apps/cli_options.h"
#include "estimate/moment_fit.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

// The solve settings tpde-cl takes from these flags and its defaults.
Options cli_options(const std::vector<std::string>& flags) {
  cli::Command cmd;
  cli::parse_flags(flags, cmd);
  return cmd.solve;
}

// The shadow rays' standard errors come from the spread of 16 independent replicates
// (trace/direct_light.h), so |error| / se follows Student's t with 15 degrees of freedom. Its
// two-sided tail, in closed form for odd degrees nu (theta = atan(t / sqrt nu)).
constexpr int kNu = 15;
double t_tail(double t, int nu = kNu) {
  const double th = std::atan(t / std::sqrt(double(nu))), c = std::cos(th), s = std::sin(th);
  double term = 1, sum = 1;
  for (int k = 1; k <= (nu - 3) / 2; ++k) term *= 2.0 * k / (2.0 * k + 1) * c * c, sum += term;
  return 1 - 2 / M_PI * (th + s * c * sum);
}

// The bound every one of n vertices passes together but once in 10^4 runs with honest errors:
// t15's two-sided 1e-4 / n quantile (12 for 25,000 vertices; 5.2 for one).
double t_bound(size_t n) {
  double lo = 0, hi = 1e4;
  for (int i = 0; i < 200; ++i) {
    const double mid = (lo + hi) / 2;
    (t_tail(mid) > 1e-4 / double(n) ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace

// Every field of Options, so that a default changed in one place and not the other fails here.
// Both refine; tpde-cl prints progress lines.
TEST(Defaults, LibraryOptionsAreTheCliDefaults) {
  const Options lib;
  const Options cli = cli_options({});
  EXPECT_EQ(cli.refine, Refine::Auto);
  EXPECT_EQ(lib.refine, cli.refine);
  EXPECT_TRUE(cli.progress);
  EXPECT_FALSE(lib.progress);
  EXPECT_FALSE(cli_options({"-q"}).progress);
  EXPECT_EQ(cli_options({"--refine", "none"}).refine, Refine::None);
  EXPECT_EQ(cli.device, lib.device);
  EXPECT_EQ(cli.estimator, lib.estimator);
  EXPECT_EQ(cli.photons, lib.photons);
  EXPECT_EQ(cli.radius, lib.radius);
  EXPECT_EQ(cli.radius_rule, lib.radius_rule);
  EXPECT_EQ(cli.seed, lib.seed);
  EXPECT_EQ(cli.sampler, lib.sampler);
  EXPECT_EQ(cli.passes, lib.passes);
  EXPECT_EQ(cli.replicates, lib.replicates);
  EXPECT_EQ(cli.target_error, lib.target_error);
  EXPECT_EQ(cli.time_limit, lib.time_limit);
  EXPECT_EQ(cli.max_edge, lib.max_edge);
  EXPECT_EQ(cli.max_vertices, lib.max_vertices);
  EXPECT_EQ(cli.crease_degrees, lib.crease_degrees);
  EXPECT_EQ(cli.max_bounces, lib.max_bounces);
  EXPECT_EQ(cli.direct, lib.direct);
  EXPECT_EQ(cli.direct_samples, lib.direct_samples);
  EXPECT_EQ(cli.plucker, lib.plucker);
  EXPECT_EQ(cli.patches_per_face, lib.patches_per_face);
  EXPECT_EQ(cli.slabs, lib.slabs);
  EXPECT_EQ(cli.tile_size, lib.tile_size);
  EXPECT_EQ(cli.memory, lib.memory);
  EXPECT_EQ(cli.image_pixels, lib.image_pixels);
  EXPECT_EQ(cli.image_bytes_per_pixel, lib.image_bytes_per_pixel);
  EXPECT_EQ(cli.concave_fix, lib.concave_fix);
  EXPECT_EQ(cli.boundary_fix, lib.boundary_fix);
  EXPECT_EQ(cli.crease_fix, lib.crease_fix);
  EXPECT_EQ(cli.moment_fit, lib.moment_fit);
  EXPECT_EQ(cli.contact_split, lib.contact_split);
  EXPECT_EQ(cli.one_sided, lib.one_sided);
  EXPECT_EQ(cli.two_sided_emitters, lib.two_sided_emitters);
  EXPECT_EQ(cli.monitor, lib.monitor);
  EXPECT_EQ(cli.skip_convex_second_hits, lib.skip_convex_second_hits);
  EXPECT_EQ(cli.grey_one_channel, lib.grey_one_channel);
  EXPECT_EQ(cli.sky, lib.sky);
  EXPECT_EQ(cli.up, lib.up);
  EXPECT_EQ(cli.sun.has_value(), lib.sun.has_value());
  // The sun's diameter is a default of its own, used once --sun is given.
  const Options sun = cli_options({"--sun", "0,1,0:1"});
  ASSERT_TRUE(sun.sun.has_value());
  EXPECT_EQ(sun.sun->diameter_degrees, Sun{}.diameter_degrees);
}

// A closed box (Le = 1, rho = 0.5, one mesh of 1-unit quads, so the refinement adds vertices:
// edges longer than 8 radii are always split) reads E = 2 pi at every vertex: pi from the shadow
// rays (every direction sees an emitter) and pi from the discs (every bounce after the first).
// Per vertex, the shadow rays' part within t_bound of the reported standard error (which also
// holds the discs' part), and the discs' part within 5 sigma of its crossings' Poisson count, sigma = pi /
// sqrt(lambda), lambda = pi A / phi (5 sqrt(kMaxFitVariance) sigma where the disc is clipped: the fit's variance
// bound), plus the reported smoothing bias. A vertex the refinement put within a radius of both ends of its edge takes
// their discs' mean (DiscSides::given; it reports no crossings, and an area above its disc's): its sigma is at most the
// larger of theirs, taken as the largest within its radius.
TEST(Defaults, ClosedBoxAtTheCliDefaultsIsTwoPiAtEveryVertex) {
  auto dir = test::scratch_dir("defaults-box");
  FurnaceBox fb;
  fb.res = 2;
  write_furnace_box((dir / "box.obj").string(), fb);
  const LoadResult lr = load_obj((dir / "box.obj").string());
  const Options o = cli_options({"--device", "cpu", "-q"});
  const Solution s = solve(lr.scene, o);
  const size_t n = s.mesh.size(), refined = s.stats.refined_vertices, first = n - refined;
  ASSERT_GT(refined, n / 2) << "the refinement must add vertices for the test to see them";
  const double phi = M_PI * 24 / double(o.photons), part = M_PI;
  auto whole = [&](size_t v) { return M_PI * double(s.disc_radius[v]) * s.disc_radius[v]; };
  auto given = [&](size_t v) { return s.disc_area[v] > 1.001 * whole(v); };
  std::vector<double> sigma(n, 0.0);
  for (size_t v = 0; v < n; ++v)
    if (!given(v))
      sigma[v] = part / std::sqrt(part * s.disc_area[v] / phi) *
                 (s.disc_area[v] < 0.999 * whole(v) ? std::sqrt(kMaxFitVariance) : 1.0);
  size_t n_given = 0;
  for (size_t v = 0; v < n; ++v) {
    if (!given(v)) continue;
    ++n_given;
    EXPECT_EQ(s.hits[v], 0u);
    for (size_t u = 0; u < n; ++u)
      if (!given(u) && length(s.mesh.pos[u] - s.mesh.pos[v]) <= 1.01f * s.disc_radius[v] &&
          dot(s.mesh.nrm[u], s.mesh.nrm[v]) > 0.99f)
        sigma[v] = std::max(sigma[v], sigma[u]);
    ASSERT_GT(sigma[v], 0.0) << "vertex " << v << " has no end within its radius";
  }
  // Per vertex, and on the means: the shadow rays' part over all vertices (independent
  // replicates per vertex), the discs' over those whose discs overlap no other's kept before them
  // (their crossings are then independent), each within 5 of its standard error.
  const double kT = t_bound(n);
  double z_direct = 0, z_discs = 0, z_refined = 0, direct_sum = 0, direct_var = 0, discs_sum = 0, discs_var = 0;
  std::vector<size_t> apart;
  for (size_t v = 0; v < n; ++v) {
    const double e = s.irradiance[v][0], direct = s.irradiance_direct[v][0], discs = e - direct;
    const double se = s.irradiance_stderr[v][0], bias = std::fabs(s.irradiance_bias[v][0]);
    const double zd = std::fabs(direct - part) / se, zp = std::max(0.0, std::fabs(discs - part) - bias) / sigma[v];
    EXPECT_LE(zd, kT) << "vertex " << v << (v >= first ? " (refined)" : "") << ": direct " << direct;
    EXPECT_LE(zp, 5.0) << "vertex " << v << (v >= first ? " (refined)" : "") << ": discs " << discs;
    z_direct = std::max(z_direct, zd), z_discs = std::max(z_discs, zp);
    if (v >= first) z_refined = std::max(z_refined, std::max(zd / kT, zp / 5));
    direct_sum += direct - part, direct_var += se * se;
    if (given(v)) continue;
    bool overlaps = false;
    for (size_t u : apart) overlaps |= length(s.mesh.pos[u] - s.mesh.pos[v]) < s.disc_radius[u] + s.disc_radius[v];
    if (overlaps) continue;
    apart.push_back(v);
    discs_sum += std::fabs(discs - part) > bias ? discs - part - std::copysign(bias, discs - part) : 0.0;
    discs_var += sigma[v] * sigma[v];
  }
  const double na = double(apart.size());
  std::printf(
      "%zu vertices (%zu refined, %zu given their ends' discs), r %.4f: worst direct %.2f se (bound %.1f), discs "
      "%.2f sigma; refined at %.2f of the bound; means: direct %+.4f (sigma %.4f), discs %+.4f (sigma %.4f, %zu "
      "vertices)\n",
      n, refined, n_given, s.stats.radius, z_direct, kT, z_discs, z_refined, direct_sum / double(n),
      std::sqrt(direct_var) / double(n), discs_sum / na, std::sqrt(discs_var) / na, apart.size());
  EXPECT_LE(std::fabs(direct_sum), 5 * std::sqrt(direct_var)) << "the shadow rays' mean";
  ASSERT_GT(apart.size(), n / 4);
  EXPECT_LE(std::fabs(discs_sum), 5 * std::sqrt(discs_var)) << "the discs' mean";
}

// A light over a black floor (16 x 16 quads) at tpde-cl's defaults: nothing reflects, so the
// discs see no photon and every floor vertex, the refinement's included, reads Lambert's formula
// at the vertex from its shadow rays alone: each within t_bound of its standard error, and their
// sum within 5 of its (the vertices' shadow rays are independent).
TEST(Defaults, LightOverABlackFloorAtTheCliDefaultsIsLambertAtEveryVertex) {
  auto dir = test::scratch_dir("defaults-light");
  LightOverFloor lf;
  write_light_over_floor((dir / "lf.obj").string(), lf);
  const LoadResult lr = load_obj((dir / "lf.obj").string());
  const Options o = cli_options({"--device", "cpu", "-q"});
  const Solution s = solve(lr.scene, o);
  const size_t n = s.mesh.size(), first = n - s.stats.refined_vertices;
  ASSERT_GT(s.stats.refined_vertices, n / 2);
  const std::vector<P3> light = light_over_floor_polygon(lf);
  const double kT = t_bound(n);
  double worst = 0, z2 = 0, sum = 0, var = 0, within[2] = {0, 0};
  size_t floor = 0;
  for (size_t v = 0; v < n; ++v) {
    const P3 x{s.mesh.pos[v].x + lr.scene.offset[0], s.mesh.pos[v].y + lr.scene.offset[1],
               s.mesh.pos[v].z + lr.scene.offset[2]};
    if (std::fabs(x[1]) > 1e-6) continue;
    ++floor;
    const double ref = lambert_irradiance(light, x, {0, 1, 0}, lf.radiance), e = s.irradiance[v][0];
    const double se = s.irradiance_stderr[v][0], z = std::fabs(e - ref) / se;
    EXPECT_EQ(s.hits[v], 0u) << "nothing reflects: the discs see no photon";
    EXPECT_EQ(s.irradiance_direct[v][0], e);
    EXPECT_LE(z, kT) << "vertex " << v << (v >= first ? " (refined)" : "") << ": " << e << " against " << ref;
    z2 += z * z, sum += e - ref, var += se * se;
    worst = std::max(worst, z);
    within[0] += z <= 1, within[1] += z <= 2;
  }
  ASSERT_GT(floor, n - 10);
  std::printf(
      "%zu floor vertices (%zu refined): worst %.1f se (bound %.1f), mean z^2 %.2f (Student's t: %.2f), "
      "within 1 and 2 se %.3f %.3f (%.3f %.3f), sum of errors %.2f of its se\n",
      floor, n - first, worst, kT, z2 / double(floor), kNu / (kNu - 2.0), within[0] / double(floor),
      within[1] / double(floor), 1 - t_tail(1), 1 - t_tail(2), sum / std::sqrt(var));
  EXPECT_LE(std::fabs(sum), 5 * std::sqrt(var)) << "the errors' sum";
  // The bars' coverage, one binomial draw per vertex: within 5 sigma of Student's (0.667 and 0.936
  // within 1 and 2 se; 8 replicates' bars held 0.632 and 0.896, a normal's would be 0.683, 0.954).
  for (int k = 1; k <= 2; ++k) {
    const double p = 1 - t_tail(k), frac = within[k - 1] / double(floor);
    EXPECT_NEAR(frac, p, 5 * std::sqrt(p * (1 - p) / double(floor))) << "the share within " << k << " se";
  }
}
