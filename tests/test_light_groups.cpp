// Light groups (--groups) and re-lighting (tpde/relight.h, tpde-cl relight): the groups add up to
// the total, a group is its own light alone (as a solve with the other lights off gives it, within
// the error bars), and a re-mix scales each group exactly and matches a solve of the re-scaled
// scene within the bars.
#include <gtest/gtest.h>

#include <tpde/devices.h>
#include <tpde/load.h>
#include <tpde/output.h>
#include <tpde/relight.h>
#include <tpde/solution.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "estimate/disc_clip.h"
#include "estimate/disc_estimator.h"
#include "estimate/estimator.h"
#include "solve/rounds.h"
#include "test_util.h"
#include "trace/emitters.h"
#include "trace/light_groups.h"
#include "trace/tracer.h"

using namespace tpde;

namespace {

// Two lamps over a floor before a wall: lampA white, lampB red; `b_scale` multiplies lampB's Ke.
std::string two_lamps(const std::string& name, double b_scale = 1.0) {
  auto dir = test::scratch_dir(name);
  test::write_file(dir / "l.mtl",
                   "newmtl white\nKd 0.7 0.7 0.7\nnewmtl warm\nKd 0 0 0\nKe 4 4 4\nnewmtl red\nKd 0 0 0\nKe " +
                       std::to_string(6 * b_scale) + " " + std::to_string(2 * b_scale) + " " +
                       std::to_string(2 * b_scale) + "\n");
  test::write_file(dir / "l.obj",
                   "mtllib l.mtl\n"
                   "o floor\nv -1 0 -1\nv -1 0 1\nv 1 0 1\nv 1 0 -1\nusemtl white\nf 1 2 3 4\n"
                   "o wall\nv -1 0 -1\nv 1 0 -1\nv 1 1 -1\nv -1 1 -1\nf 5 6 7 8\n"
                   "o lampA\nv -0.7 1 -0.2\nv -0.3 1 -0.2\nv -0.3 1 0.2\nv -0.7 1 0.2\nusemtl warm\nf 9 10 11 12\n"
                   "o lampB\nv 0.3 1 -0.2\nv 0.7 1 -0.2\nv 0.7 1 0.2\nv 0.3 1 0.2\nusemtl red\nf 13 14 15 16\n");
  return (dir / "l.obj").string();
}

Options options(uint64_t photons) {
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.photons = photons;
  return o;
}

double rel_gap(double a, double b) { return std::fabs(a - b) / std::max({std::fabs(a), std::fabs(b), 1e-12}); }

// The RMS over the lit vertex sides of (a - b) / (their combined error) in channel 0, and how
// many sides it counts: about 1 when two estimates of one light agree as their bars say.
std::pair<double, size_t> rms_z(const std::vector<std::array<double, 3>>& a,
                                const std::vector<std::array<double, 3>>& sa,
                                const std::vector<std::array<double, 3>>& b,
                                const std::vector<std::array<double, 3>>& sb) {
  double s = 0;
  size_t n = 0;
  for (size_t v = 0; v < a.size(); ++v) {
    const double se = std::hypot(sa[v][0], sb[v][0]);
    if (!(se > 0) || a[v][0] + b[v][0] <= 0) continue;
    const double z = (a[v][0] - b[v][0]) / se;
    s += z * z, ++n;
  }
  return {n ? std::sqrt(s / double(n)) : 0.0, n};
}

}  // namespace

TEST(LightGroups, ByEmitterByMaterialOrByList) {
  const LoadResult lr = load_obj(two_lamps("groups-names"));
  DistantLights sky;
  sky.sky = {0.5f, 0.5f, 0.5f};
  const LightGroups by_mesh(lr.scene, sky, "emitters");
  EXPECT_EQ(by_mesh.names(), (std::vector<std::string>{"lampA", "lampB", "sky"}));
  const LightGroups by_mat(lr.scene, DistantLights{}, "materials");
  EXPECT_EQ(by_mat.names(), (std::vector<std::string>{"warm", "red"}));
  // A list: what it leaves out (lampB, the sky) is `other`.
  const LightGroups list(lr.scene, sky, "left=lampA");
  EXPECT_EQ(list.names(), (std::vector<std::string>{"left", "other"}));
  EXPECT_EQ(list.sky(), 1);
  for (uint32_t t = 0; t < lr.scene.triangles.size(); ++t) {
    const std::string& mesh = lr.scene.meshes[lr.scene.triangles[t].mesh].name;
    const uint16_t want = mesh == "lampA" ? 0 : mesh == "lampB" ? 1 : LightGroups::kNone;
    EXPECT_EQ(list.of_triangle(t), want) << mesh;
  }
  auto refused = [&](const std::string& spec, const std::string& words) {
    try {
      LightGroups g(lr.scene, sky, spec);
      ADD_FAILURE() << spec << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  refused("lamps=lampA,lampC", "'lampC' is no emitting mesh");
  refused("floor", "'floor' is no emitting mesh");  // it does not emit
  refused("a=lampA;b=lampA", "in both 'a' and 'b'");
  refused("a=lampA;;b=lampB", "an empty group");
  refused("sun", "'sun' is no emitting mesh");  // the scene has no sun
  refused("a=lampA,lampA", "'lampA' is named twice in 'a'");
  // lampA's triangles are of material warm, but the mesh named in B takes them: A holds nothing.
  refused("A=warm;B=lampA", "the group 'A' holds no light");
  // Names as the columns take them, none repeating another group's or the total's columns, case
  // aside: "stderr" would write irradiance_stderr_r, the total's standard error.
  const LightGroups named(lr.scene, sky, "Lamp=lampA;lamp=lampB;stderr=sky");
  EXPECT_EQ(named.names(), (std::vector<std::string>{"Lamp", "lamp_2", "stderr_2"}));
  EXPECT_EQ(LightGroups(lr.scene, sky, "a b=lampA;x=lampB;stderr_x=sky").names(),
            (std::vector<std::string>{"a_b", "x", "stderr_x_2"}));
}

// The estimator keeps the groups apart in one walk (each bucketed ray carries its group): on the
// CPU and on PoCL it gives every group, vertex and side the crossings, sums and squares of a walk
// per group over that group's segments alone (PassEstimator's simple form), the sums within float
// rounding, the direction sums (--sh) too; and the total is the groups' sum.
TEST(LightGroups, OneWalkGivesEachGroupWhatAWalkOfItsOwnSegmentsGives) {
  const LoadResult lr = load_obj(two_lamps("groups-walk"));
  DistantLights sky;
  sky.sky = {0.3f, 0.3f, 0.3f};
  Options o = options(60000);
  o.sky = sky.sky;
  o.sh = true;  // the direction sums come from the same walk
  const LightGroups groups(lr.scene, sky, "emitters");
  ASSERT_EQ(groups.size(), 3u);
  Tracer tracer(lr.scene, sky);
  tracer.set_groups(&groups);
  TracedPass pass;
  trace_pass(tracer, o, 0, 0, 1, pass, &groups);
  ASSERT_EQ(pass.ends.size(), 3u);
  SampleMesh m = build_sample_mesh(lr.scene);
  refine_max_edge(m, 0.1f);
  const float r = 0.1f;
  const DiscClips clips = compute_disc_clips(tracer, m, r, 30.f);
  std::vector<std::unique_ptr<Estimator>> backends;
  backends.push_back(make_cpu_estimator());
  if (pocl_available()) backends.push_back(make_cl_estimator(DeviceSpec::parse("pocl")));
  std::vector<std::vector<VertexSums>> one_walk;
  for (auto& be : backends) {
    DiscEstimator de(*be, m, clips, lr.scene.face_normals(), disc_setup(o, r, lr.scene.radius, 3));
    const size_t n = m.size(), G = groups.size();
    VertexSums a(n), b(n);
    std::vector<VertexSums> ga(G, VertexSums(n)), gb(G, VertexSums(n));
    PassCounters pc;
    de.add_pass_groups(pass.segs, pass.ends, a, ga, pc, "", {});
    de.PassEstimator::add_pass_groups(pass.segs, pass.ends, b, gb, pc, "", {});
    uint64_t hits = 0;
    for (size_t v = 0; v < n; ++v)
      for (int side = 0; side < 2; ++side) {
        const SideSums& ta = a.side(v, side != 0);
        std::array<double, 3> sum{0, 0, 0};
        uint64_t h = 0;
        for (size_t g = 0; g < G; ++g) {
          const SideSums &x = ga[g].side(v, side != 0), &y = gb[g].side(v, side != 0);
          ASSERT_EQ(x.hits, y.hits) << be->name() << " vertex " << v << " group " << g;
          for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(x.sum[c], y.sum[c], 1e-6 * y.sum[c] + 1e-30) << be->name() << " vertex " << v;
            EXPECT_NEAR(x.sq[c], y.sq[c], 1e-6 * y.sq[c] + 1e-30) << be->name() << " vertex " << v;
            EXPECT_EQ(x.pass_sq[c], x.sum[c] * x.sum[c]);
            sum[c] += x.sum[c];
          }
          h += x.hits;
        }
        EXPECT_EQ(ta.hits, h);
        for (int c = 0; c < 3; ++c) {
          EXPECT_EQ(ta.sum[c], sum[c]) << "the total is the groups' sum";
          EXPECT_NEAR(ta.sum[c], b.side(v, side != 0).sum[c], 1e-6 * ta.sum[c] + 1e-30);
        }
        EXPECT_EQ(a.cand[v], b.cand[v]) << "one walk tests what the walks per group test";
        ASSERT_TRUE(a.directional() && b.directional());
        for (size_t ax = 0; ax < 3; ++ax)
          for (int c = 0; c < 3; ++c) {
            const double got = side ? a.dir_back[v].m[ax][c] : a.dir[v].m[ax][c];
            const double want = side ? b.dir_back[v].m[ax][c] : b.dir[v].m[ax][c];
            EXPECT_NEAR(got, want, 1e-6 * ta.sum[c] + 1e-30) << "direction sums, vertex " << v;
          }
        hits += h;
      }
    EXPECT_GT(hits, 10000u);
    for (size_t g = 0; g < G; ++g) {
      uint64_t gh = 0;
      for (size_t v = 0; v < n; ++v) gh += ga[g].front[v].hits + ga[g].back[v].hits;
      EXPECT_GT(gh, 1000u) << "group " << groups.names()[g] << " crosses the discs";
    }
    one_walk.push_back(std::move(ga));
  }
  // The same crossings on both back ends, the sums within float rounding.
  for (size_t k = 1; k < one_walk.size(); ++k)
    for (size_t g = 0; g < one_walk[0].size(); ++g)
      for (size_t v = 0; v < m.size(); ++v) {
        ASSERT_EQ(one_walk[k][g].front[v].hits, one_walk[0][g].front[v].hits) << "vertex " << v;
        ASSERT_EQ(one_walk[k][g].back[v].hits, one_walk[0][g].back[v].hits) << "vertex " << v;
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR(one_walk[k][g].front[v].sum[c], one_walk[0][g].front[v].sum[c],
                      1e-6 * one_walk[0][g].front[v].sum[c] + 1e-30);
      }
}

// Every vertex side's irradiance, its radiosity and (with one group) its standard error are the
// groups' sum, through the shadow rays, the photon passes and the refinement's new vertices, given
// ones included.
TEST(LightGroups, AddUpToTheTotal) {
  const LoadResult lr = load_obj(two_lamps("groups-sum"));
  for (const char* spec : {"emitters", "all=lampA,lampB"}) {
    Options o = options(40000);
    o.groups = spec;
    o.passes = 2;
    const Solution sol = solve(lr.scene, o);
    ASSERT_GT(sol.stats.refined_vertices, 0u);
    ASSERT_EQ(sol.groups.size(), std::string(spec) == "emitters" ? 2u : 1u);
    EXPECT_EQ(sol.stats.light_groups.size(), sol.groups.size());
    size_t lit = 0;
    for (size_t v = 0; v < sol.mesh.size(); ++v)
      for (int c = 0; c < 3; ++c) {
        double e = 0, eb = 0, b = 0, bb = 0;
        for (const Solution::Group& g : sol.groups)
          e += g.irradiance[v][c], eb += g.irradiance_back[v][c], b += g.radiosity[v][c], bb += g.radiosity_back[v][c];
        EXPECT_LT(rel_gap(e, sol.irradiance[v][c]), 1e-9) << v;
        EXPECT_LT(rel_gap(eb, sol.irradiance_back[v][c]), 1e-9) << v;
        EXPECT_LT(rel_gap(b, sol.radiosity[v][c]), 1e-9) << v;
        EXPECT_LT(rel_gap(bb, sol.radiosity_back[v][c]), 1e-9) << v;
        if (sol.groups.size() == 1) {
          EXPECT_LT(rel_gap(sol.groups[0].irradiance_stderr[v][c], sol.irradiance_stderr[v][c]), 1e-6) << v;
        }
        lit += sol.irradiance[v][c] > 0;
      }
    EXPECT_GT(lit, sol.mesh.size());
  }
}

// A group's light is its lamp's alone: against a solve of the scene with the other lamp off, on
// the same mesh (no refinement), the two agree within their error bars, and lampB's group of a
// run with lampB doubled is twice the first run's, within the bars again. The re-mix of the first
// run with lampB scaled by 2 is the doubled run's total, within the bars.
TEST(LightGroups, AGroupIsItsLightAloneAndARemixIsTheRescaledScene) {
  Options o = options(200000);
  o.refine = Refine::None;
  o.max_edge = 0.2;
  o.groups = "emitters";
  Solution both = solve(load_obj(two_lamps("groups-both")).scene, o);
  o.groups.clear();
  const Solution a_only = solve(load_obj(two_lamps("groups-a-only", 0.0)).scene, o);
  const Solution doubled = solve(load_obj(two_lamps("groups-doubled", 2.0)).scene, o);
  ASSERT_EQ(both.mesh.size(), a_only.mesh.size());
  ASSERT_EQ(both.mesh.size(), doubled.mesh.size());
  const Solution::Group& A = both.groups[0];
  const auto [z_a, n_a] = rms_z(A.irradiance, A.irradiance_stderr, a_only.irradiance, a_only.irradiance_stderr);
  EXPECT_GT(n_a, both.mesh.size() / 2);
  EXPECT_LT(z_a, 2.0) << "group lampA against the scene with lampA alone";
  relight(both, {{"lampB", {2, 2, 2}}});
  const auto [z_d, n_d] = rms_z(both.irradiance, both.irradiance_stderr, doubled.irradiance, doubled.irradiance_stderr);
  EXPECT_GT(n_d, both.mesh.size() / 2);
  EXPECT_LT(z_d, 2.0) << "the re-mix against the solve with lampB doubled";
}

TEST(Relight, ScalesAndTintsEachGroupExactly) {
  Options o = options(20000);
  o.groups = "emitters";
  const Solution sol = solve(load_obj(two_lamps("relight-exact")).scene, o);
  Solution mix = sol;
  relight(mix, {{"lampA", {1, 0.5, 0.25}}, {"lampB", {3, 3, 3}}});
  const std::array<double, 3> ka{1, 0.5, 0.25};
  for (size_t v = 0; v < sol.mesh.size(); ++v)
    for (int c = 0; c < 3; ++c) {
      const double want = ka[c] * sol.groups[0].irradiance[v][c] + 3 * sol.groups[1].irradiance[v][c];
      EXPECT_LT(rel_gap(mix.irradiance[v][c], want), 1e-12) << v;
      const double rad = ka[c] * sol.groups[0].radiosity[v][c] + 3 * sol.groups[1].radiosity[v][c];
      EXPECT_LT(rel_gap(mix.radiosity[v][c], rad), 1e-12) << v;
      EXPECT_LT(rel_gap(mix.groups[1].irradiance[v][c], 3 * sol.groups[1].irradiance[v][c]), 1e-12) << v;
    }
  try {
    relight(mix, {{"lampC", {1, 1, 1}}});
    ADD_FAILURE() << "an unknown group was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("it has lampA, lampB"), std::string::npos) << e.what();
  }
  Solution none = solve(load_obj(two_lamps("relight-none")).scene, options(5000));
  EXPECT_THROW(relight(none, {}), std::invalid_argument);
}

// Through the command line: a solve with --groups writes the groups' columns, `relight` re-mixes
// them into a new PLY (and an image) that can be re-lit again, and refuses a group the result
// does not have before writing anything.
TEST(Relight, CommandRemixesASavedResult) {
  const std::string obj = two_lamps("relight-cli");
  const std::string d = std::filesystem::path(obj).parent_path().string();
  const auto solved =
      test::run_cli("--device cpu --photons 20000 -q --groups emitters " + obj + " -o " + d + "/r.ply --size 48x32");
  ASSERT_EQ(solved.status, 0) << solved.output;
  const auto relit = test::run_cli("relight " + d + "/r.ply --scale lampB=0 -q -o " + d +
                                   "/s.ply --size 48x32 --image " + d + "/s.png");
  ASSERT_EQ(relit.status, 0) << relit.output;
  EXPECT_TRUE(std::filesystem::exists(d + "/s.png"));
  const SavedResult r = read_result(d + "/r.ply"), s = read_result(d + "/s.ply");
  ASSERT_EQ(r.solution.groups.size(), 2u);
  ASSERT_EQ(s.solution.groups.size(), 2u);
  EXPECT_EQ(s.solution.groups[1].name, "lampB");
  for (size_t v = 0; v < r.solution.mesh.size(); ++v)
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(s.solution.irradiance[v][c], r.solution.groups[0].irradiance[v][c],
                  1e-6 * (1 + r.solution.groups[0].irradiance[v][c]));
      EXPECT_EQ(s.solution.groups[1].irradiance[v][c], 0.0);
    }
  const auto unknown = test::run_cli("relight " + d + "/r.ply --scale lampC=2 -o " + d + "/t.ply");
  EXPECT_EQ(unknown.status, 1) << unknown.output;
  EXPECT_NE(unknown.output.find("'lampC' is no light group of the result; it has lampA, lampB"), std::string::npos)
      << unknown.output;
  EXPECT_FALSE(std::filesystem::exists(d + "/t.ply"));
  const auto malformed = test::run_cli("relight " + d + "/r.ply --scale lampA=x -o " + d + "/t.ply");
  EXPECT_EQ(malformed.status, 2) << malformed.output;
  EXPECT_NE(malformed.output.find("--scale: expected GROUP=K, got 'lampA=x'"), std::string::npos) << malformed.output;
  // glTF: each group's attributes, named after it in capitals.
  const auto glb = test::run_cli("--device cpu --photons 5000 -q --groups emitters " + obj + " -o " + d + "/r.glb");
  ASSERT_EQ(glb.status, 0) << glb.output;
  const std::string bytes = test::slurp(d + "/r.glb");
  for (const char* a : {"\"_IRRADIANCE_LAMPA\"", "\"_RADIOSITY_LAMPB\"", "\"_IRRADIANCE_STDERR_LAMPB\""})
    EXPECT_NE(bytes.find(a), std::string::npos) << a;
  // A glTF result re-lights as the PLY does (the names from its extras, the values from its attributes).
  const auto from_glb = test::run_cli("relight " + d + "/r.glb --scale lampB=0 -q -o " + d + "/t.ply");
  ASSERT_EQ(from_glb.status, 0) << from_glb.output;
  const SavedResult g = read_result(d + "/r.glb"), t = read_result(d + "/t.ply");
  ASSERT_EQ(g.solution.groups.size(), 2u);
  EXPECT_EQ(g.solution.groups[0].name, "lampA");
  for (size_t v = 0; v < g.solution.mesh.size(); ++v)
    EXPECT_NEAR(t.solution.irradiance[v][1], g.solution.groups[0].irradiance[v][1],
                1e-6 * (1 + g.solution.groups[0].irradiance[v][1]));
  const auto fit =
      test::run_cli("--device cpu --photons 1000 -q --groups emitters --moment-fit " + obj + " -o " + d + "/u.ply");
  EXPECT_EQ(fit.status, 2) << fit.output;
  EXPECT_NE(fit.output.find("light groups do not work with --moment-fit"), std::string::npos) << fit.output;
  // A group's value that is no finite float (the first group column of vertex 0, after the total's
  // 31 floats) is refused as the total's would be.
  std::string ply = test::slurp(d + "/r.ply");
  const size_t body = ply.find("end_header\n") + 11;
  const float nan = std::nanf("");
  std::memcpy(&ply[body + 31 * sizeof(float)], &nan, sizeof nan);
  test::write_file(d + "/nan.ply", ply);
  const auto not_finite = test::run_cli("relight " + d + "/nan.ply --scale lampA=1 -o " + d + "/t2.ply");
  EXPECT_EQ(not_finite.status, 1) << not_finite.output;
  EXPECT_NE(not_finite.output.find("vertex 0's light group 'lampA' is not a finite float"), std::string::npos)
      << not_finite.output;
  const auto bad_groups = test::run_cli("--device cpu --photons 1000 -q --groups lampC " + obj + " -o " + d + "/u.ply");
  EXPECT_EQ(bad_groups.status, 2) << bad_groups.output;
  EXPECT_NE(bad_groups.output.find("--groups: 'lampC' is no emitting mesh"), std::string::npos) << bad_groups.output;
}
