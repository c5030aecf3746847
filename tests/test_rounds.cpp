// Rounds (--target-error, --time-limit) on the six-mesh furnace, whose exact answer is known: a
// run stops at the first round whose relative error (error_summary) is at most the target; it then
// is bit for bit the run of the same photons in one go (--photons K N --passes K, same radius),
// standard errors included; its error bars are honest about the exact answer; a time limit
// shorter than a round stops after the first round, one of four one-round solves holds several.
// No test asserts how long anything takes.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include <tpde/solution.h>
#include "solve/rounds.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

constexpr uint64_t kRound = 100000;
constexpr float kRadius = 0.1f;

// Random photons (independent: the error bars' honesty is checked); the time-limit test runs the
// default sampler.
Solution solve_furnace(const Scene& s, uint64_t photons, uint64_t passes, double target, double time_limit = 0,
                       Sampler sampler = Sampler::Random) {
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.sampler = sampler;
  o.device = DeviceSpec::parse("cpu");
  o.photons = photons;
  o.passes = passes;
  o.radius = kRadius;
  o.target_error = target;
  o.time_limit = time_limit;
  return solve(s, o);
}

Scene furnace(const std::string& name) {
  auto dir = test::scratch_dir(name);
  FurnaceBox fb;
  fb.six_meshes = true;
  write_furnace_box((dir / "box.obj").string(), fb);
  return load_obj((dir / "box.obj").string()).scene;
}

}  // namespace

TEST(Rounds, TargetErrorStopsAtTheFirstRoundThatReachesItAndEqualsOneRun) {
  const Scene s = furnace("rounds-target");
  // The error after one round; a target between the errors of 2 and 3 rounds (error ~ 1 / sqrt(N))
  // needs about 3.
  const double e1 = solve_furnace(s, kRound, 1, 0).stats.error_rms;
  ASSERT_GT(e1, 0.0);
  const double target = e1 / std::sqrt(2.5);
  const Solution t = solve_furnace(s, kRound, 1, target);
  const uint64_t k = t.stats.rounds;
  EXPECT_EQ(t.stats.stopped_by, "target");
  EXPECT_GE(k, 2u);
  EXPECT_EQ(t.stats.photons, k * kRound);
  EXPECT_LE(t.stats.error_rms, target);
  // One round fewer had not reached it.
  EXPECT_GT(solve_furnace(s, (k - 1) * kRound, k - 1, 0).stats.error_rms, target);
  // The same photons in one run: the same bits.
  const Solution one = solve_furnace(s, k * kRound, k, 0);
  ASSERT_EQ(one.irradiance.size(), t.irradiance.size());
  for (size_t v = 0; v < t.irradiance.size(); ++v) {
    ASSERT_EQ(one.hits[v], t.hits[v]) << "vertex " << v;
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(one.irradiance[v][c], t.irradiance[v][c]) << "vertex " << v;
      ASSERT_EQ(one.irradiance_stderr[v][c], t.irradiance_stderr[v][c]) << "vertex " << v;
      ASSERT_EQ(one.radiosity[v][c], t.radiosity[v][c]) << "vertex " << v;
    }
  }
  EXPECT_EQ(one.stats.error_rms, t.stats.error_rms);
  // Its error bars are honest: the RMS of (E - exact) / sigma is about 1 (n vertices: within
  // 4 sqrt(2 / n) of 1 for its square, as in test_stderr.cpp).
  const double exact = 2 * M_PI;
  double z2 = 0;
  for (size_t v = 0; v < t.irradiance.size(); ++v)
    z2 += std::pow((t.irradiance[v][0] - exact) / t.irradiance_stderr[v][0], 2);
  const double n = double(t.irradiance.size());
  EXPECT_NEAR(z2 / n, 1.0, 4 * std::sqrt(2 / n));
}

TEST(Rounds, RoundsInPassesEqualOneRunInAsManyPasses) {
  const Scene s = furnace("rounds-passes");
  // A limit shorter than any round: one round.
  const Solution t = solve_furnace(s, kRound, 9, 0, 1e-3, Sampler::Sobol);
  EXPECT_EQ(t.stats.rounds, 1u);
  EXPECT_EQ(t.stats.stopped_by, "time");
  EXPECT_EQ(t.stats.photons, kRound);
  EXPECT_EQ(t.stats.passes, 9u);
  const Solution one = solve_furnace(s, kRound, 9, 0, 0, Sampler::Sobol);
  EXPECT_EQ(one.stats.rounds, 1u);
  EXPECT_EQ(one.stats.stopped_by, "");
  for (size_t v = 0; v < t.irradiance.size(); ++v)
    ASSERT_EQ(one.irradiance[v][0], t.irradiance[v][0]) << "vertex " << v;
}

// A time limit several rounds long: the rounds go on while another fits (the first round alone
// takes a quarter of the limit at most), stop saying "time", and are bit for bit one run of the
// same photons (round k traces photons k N to (k + 1) N - 1 of the same seed).
TEST(Rounds, ATimeLimitOfSeveralRoundsEqualsOneRunOfThoseRounds) {
  const Scene s = furnace("rounds-time");
  constexpr uint64_t kSmall = 20000;
  // The limit: four times a whole one-round solve (setup included), at least 0.5 s, so that two
  // rounds fit however slow the build (the sanitizers) or the machine.
  const auto t0 = std::chrono::steady_clock::now();
  solve_furnace(s, kSmall, 1, 0);
  const double once = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double limit = std::max(0.5, 4 * once);
  const Solution t = solve_furnace(s, kSmall, 1, 0, limit);
  const uint64_t k = t.stats.rounds;
  EXPECT_EQ(t.stats.stopped_by, "time");
  ASSERT_GE(k, 2u) << "a " << limit << " s limit must hold several rounds of " << kSmall << " photons";
  EXPECT_EQ(t.stats.photons, k * kSmall);
  const Solution one = solve_furnace(s, k * kSmall, k, 0);
  ASSERT_EQ(one.irradiance.size(), t.irradiance.size());
  for (size_t v = 0; v < t.irradiance.size(); ++v) {
    ASSERT_EQ(one.hits[v], t.hits[v]) << "vertex " << v;
    ASSERT_EQ(one.irradiance[v][0], t.irradiance[v][0]) << "vertex " << v;
    ASSERT_EQ(one.irradiance_stderr[v][0], t.irradiance_stderr[v][0]) << "vertex " << v;
  }
}

// Sobol photons: each round is Options::replicates (4) passes, each scrambled by its index over the
// rounds; k rounds are one run of 4 k passes, error bars included, bit for bit.
TEST(Rounds, SobolRoundsEqualOneRunOfAsManyPasses) {
  const Scene s = furnace("rounds-sobol");
  const double e1 = solve_furnace(s, kRound, 1, 0, 0, Sampler::Sobol).stats.error_rms;
  const Solution t = solve_furnace(s, kRound, 1, e1 / std::sqrt(2.5), 0, Sampler::Sobol);
  const uint64_t k = t.stats.rounds;
  ASSERT_GE(k, 2u);
  EXPECT_EQ(t.stats.passes, 4 * k);
  const Solution one = solve_furnace(s, k * kRound, 4 * k, 0, 0, Sampler::Sobol);
  for (size_t v = 0; v < t.irradiance.size(); ++v) {
    ASSERT_EQ(one.irradiance[v][0], t.irradiance[v][0]) << "vertex " << v;
    ASSERT_EQ(one.irradiance_stderr[v][0], t.irradiance_stderr[v][0]) << "vertex " << v;
  }
  EXPECT_EQ(one.stats.error_rms, t.stats.error_rms);
}

// A target under what the discs' smoothing bias alone leaves (a wide disc over a lit floor): more
// photons cannot meet it, so the rounds stop as soon as the bias shows, and say so.
TEST(Rounds, ATargetUnderTheDiscBiasStopsAndSaysSo) {
  auto dir = test::scratch_dir("rounds-floor");
  LightOverFloor lf;
  lf.res = 32;
  write_light_over_floor((dir / "lf.obj").string(), lf);
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.direct = Direct::Photons;
  o.photons = 200000;
  o.radius = 0.15;
  o.target_error = 0.002;
  o.time_limit = 60;  // a bound should the rule fail: it stops after a few rounds
  const Solution s = solve(load_obj((dir / "lf.obj").string()).scene, o);
  EXPECT_EQ(s.stats.stopped_by, "floor") << s.stats.rounds << " rounds";
  EXPECT_LE(s.stats.rounds, 4u);
  EXPECT_GE(s.stats.error_floor, o.target_error);
  EXPECT_GT(s.stats.error_bias, 0.0);
  EXPECT_GE(s.stats.error_rms, s.stats.error_bias);
  const test::CliOutcome r = test::run_cli(
      "--device cpu --direct photons --photons 200000 --radius 0.15 --target-error "
      "0.002 " +
      (dir / "lf.obj").string() + " -o " + (dir / "lf.ply").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("target error out of reach after"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("a smaller --radius lowers the bias"), std::string::npos) << r.output;
}

TEST(Rounds, CliReportsThePhotonsUsedAndTheErrorReached) {
  auto dir = test::scratch_dir("rounds-cli");
  FurnaceBox fb;
  fb.six_meshes = true;
  write_furnace_box((dir / "box.obj").string(), fb);
  const test::CliOutcome r =
      test::run_cli("--device cpu --photons 50000 --radius 0.1 --target-error 0.5 " + (dir / "box.obj").string() +
                    " -o " + (dir / "box.ply").string() + " --stats " + (dir / "s.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("target error reached after 1 round, 50000 photons in all"), std::string::npos) << r.output;
  const std::string json = test::slurp(dir / "s.json");
  EXPECT_NE(json.find("\"stopped_by\": \"target\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"rounds\": 1"), std::string::npos) << json;
}

// Too few crossings to tell an error from: rounds of one photon (whose spread is 0) never meet a
// target, nor does a scene no photon lights (no side counted); both run to the time limit. The
// furnace needs at least 10 crossings a side on average before its target counts.
TEST(Rounds, TargetErrorIsNotMetOnTooFewCrossingsOrNoLitSide) {
  const Scene s = furnace("rounds-few");
  const Solution one = solve_furnace(s, 1, 1, 0.5, 0.5);
  EXPECT_EQ(one.stats.stopped_by, "time") << "met after " << one.stats.rounds << " rounds";
  auto dir = test::scratch_dir("rounds-dark");
  LightOverFloor lf;
  lf.floor_faces_down = true;  // the floor's front faces away from the light: one-sided, nothing lit
  write_light_over_floor((dir / "lf.obj").string(), lf);
  const Scene dark = load_obj((dir / "lf.obj").string()).scene;
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.photons = 1000;
  o.one_sided = true;
  o.target_error = 0.05;
  o.time_limit = 0.5;
  const Solution d = solve(dark, o);
  EXPECT_EQ(d.stats.error_sides, 0u);
  EXPECT_EQ(d.stats.stopped_by, "time");
}

// A light over a black floor at the defaults (--direct rays): nothing reflects, so the discs'
// part is exactly 0 and the shadow rays carry the whole error. --target-error 2% is then met in
// the first round, by the shadow rays' share (2% / sqrt 2 a side, not their default 2%): the true
// RMS relative error against Lambert's formula at the vertices lies within the target, and above
// half of it (no rays spent far beyond it).
TEST(Rounds, ShadowRaysAloneMeetATargetWhereNothingReflects) {
  auto dir = test::scratch_dir("rounds-rays");
  LightOverFloor lf;
  write_light_over_floor((dir / "lf.obj").string(), lf);
  const LoadResult lr = load_obj((dir / "lf.obj").string());
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.photons = kRound;
  o.target_error = 0.02;
  o.time_limit = 30;  // a bound should the rule fail
  const Solution s = solve(lr.scene, o);
  EXPECT_EQ(s.stats.stopped_by, "target") << s.stats.rounds << " rounds";
  EXPECT_EQ(s.stats.rounds, 1u);
  EXPECT_TRUE(s.stats.error_measured);
  const std::vector<P3> light = light_over_floor_polygon(lf);
  double sq = 0;
  int n = 0;
  for (size_t v = 0; v < s.mesh.size(); ++v) {
    const P3 x{s.mesh.pos[v].x + lr.scene.offset[0], s.mesh.pos[v].y + lr.scene.offset[1],
               s.mesh.pos[v].z + lr.scene.offset[2]};
    if (std::fabs(x[1]) > 1e-6) continue;
    const double ref = lambert_irradiance(light, x, {0, 1, 0}, lf.radiance);
    sq += (s.irradiance[v][0] / ref - 1) * (s.irradiance[v][0] / ref - 1), ++n;
  }
  ASSERT_GT(n, 250);
  const double rms = std::sqrt(sq / n);
  std::printf("true RMS relative error %.3f%% over %d vertices, predicted %.3f%%\n", 100 * rms, n,
              100 * s.stats.error_rms);
  EXPECT_LE(rms, o.target_error);
  EXPECT_GE(rms, 0.5 * o.target_error);
}

// The floor stops the rounds only once it has held since the round of half the photons: a bias read
// through the estimates' noise falls as that noise does (1 / sqrt 2 when the photons double).
TEST(Rounds, AFloorStopsOnlyOnceItHoldsAsThePhotonsDouble) {
  ErrorFloor held;
  EXPECT_FALSE(held.holds(100, 0.10, 0.05)) << "no round of half the photons yet";
  EXPECT_TRUE(held.holds(200, 0.095, 0.05));
  ErrorFloor noise;
  EXPECT_FALSE(noise.holds(100, 0.10, 0.05));
  EXPECT_FALSE(noise.holds(200, 0.10 / std::sqrt(2.0), 0.05)) << "it fell as noise does";
  EXPECT_FALSE(noise.holds(300, 0.06, 0.05)) << "it fell from round 1's 10%";
  ErrorFloor below;
  EXPECT_FALSE(below.holds(100, 0.04, 0.05));
  EXPECT_FALSE(below.holds(200, 0.04, 0.05)) << "under the target";
}
