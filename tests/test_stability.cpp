// Numerical stability: the same scene far from the origin or at another scale gives the same
// answer; degenerate geometry and extreme radii give finite results that match the oracle;
// float accumulation does not lose many tiny weights; the same seed gives the same output for
// any thread count and (to rounding) any pass count; an interrupted run leaves nothing behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <cfloat>
#include <fstream>
#include <regex>
#include <sstream>

#include "estimate_helper.h"
#include "estimate_vertex.h"
#include <tpde/solution.h>
#include <tpde/output.h>
#include "testkit/scene_gen.h"
#include "trace/tracer.h"

using namespace tpde;
using namespace tpde::dev;

namespace {

// Copies an OBJ with every `v` line mapped to s * v + t (and its MTL beside it).
std::string transformed(const std::filesystem::path& dir, const std::string& src, double s, double t) {
  std::ifstream in(src);
  std::ostringstream out;
  std::string line;
  out.precision(17);
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) == 0) {
      std::istringstream l(line.substr(2));
      double x, y, z;
      l >> x >> y >> z;
      out << "v " << s * x + t << " " << s * y + t << " " << s * z + t << "\n";
    } else {
      out << line << "\n";
    }
  }
  std::filesystem::copy_file(std::filesystem::path(src).replace_extension(".mtl"), dir / "cornell-box.mtl",
                             std::filesystem::copy_options::overwrite_existing);
  std::string name = "t" + std::to_string(s) + "_" + std::to_string(t) + ".obj";
  std::string text = std::regex_replace(out.str(), std::regex("mtllib [^\n]*"), "mtllib cornell-box.mtl");
  return test::write_file(dir / name, text);
}

}  // namespace

// Ke is a radiance, so scaling the scene scales the emitted power with the area and leaves the
// irradiance unchanged (for a fixed power it would scale as 1 / s^2). Within 1% of the largest
// value at every vertex; translation by 10^6 alone gives exactly the same numbers (positions are
// read in double precision and recentred before they become floats).
TEST(Stability, TranslationAndScaleChangeNothingButUnits) {
  auto dir = test::scratch_dir("transform");
  const std::string cb = test::source_dir() + "/scenes/cornell-box.obj";
  const float r = 10.f;
  const uint64_t N = 200000;
  Solution ref = test::solve_obj(cb, N, r);
  double emax = 0;
  for (const auto& e : ref.irradiance) emax = std::max(emax, e[0]);
  for (auto [s, t] : {std::pair{1.0, 1e6}, std::pair{1e-3, 0.0}, std::pair{1e3, 0.0}, std::pair{1e-3, 1e3}}) {
    Solution got = test::solve_obj(transformed(dir, cb, s, t), N, float(r * s));
    ASSERT_EQ(got.mesh.size(), ref.mesh.size());
    double worst = 0;
    for (size_t v = 0; v < ref.mesh.size(); ++v)
      for (int c = 0; c < 3; ++c) {
        ASSERT_TRUE(std::isfinite(got.irradiance[v][c]));
        worst = std::max(worst, std::fabs(got.irradiance[v][c] - ref.irradiance[v][c]));
      }
    if (s == 1.0)
      EXPECT_EQ(worst, 0.0) << "translation " << t;
    else
      EXPECT_LE(worst, 0.01 * emax) << "scale " << s << " translation " << t;
  }
}

TEST(Stability, DegenerateGeometryAndExtremeRadiiStayFiniteAndMatchTheOracle) {
  auto dir = test::scratch_dir("degenerate");
  // A closed box whose light lies in the ceiling's plane, plus a duplicated face, a sliver
  // (1e-7 wide), a zero-area triangle and a quad whose diagonal is a hair from collinear.
  test::write_file(dir / "d.mtl", "newmtl w\nKd 0.7 0.7 0.7\nnewmtl lamp\nKd 0.5 0.5 0.5\nKe 5 5 5\n");
  std::string obj = "mtllib d.mtl\n"
                    "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
                    "g box\nusemtl w\nf 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 4 3 7 8\nf 1 4 8 5\nf 2 6 7 3\n"
                    "f 1 5 6 2\n"  // duplicate of the floor
                    "v -0.3 1 -0.3\nv 0.3 1 -0.3\nv 0.3 1 0.3\nv -0.3 1 0.3\n"
                    "g light\nusemtl lamp\nf 9 10 11 12\n"  // coplanar with the ceiling, facing down
                    "v 0 -1 0\nv 0.5 -1 0\nv 0.25 -1 0.0000001\nv 0.1 -0.5 0.1\nv 0.2 -0.5 0.2\nv 0.3 -0.5 0.3\n"
                    "g bad\nusemtl w\nf 13 14 15\nf 16 17 18\n";
  LoadResult lr = load_obj(test::write_file(dir / "d.obj", obj));
  const Scene& s = lr.scene;
  for (float frac : {1e-6f, 0.02f, 2.0f}) {
    Options o;
    o.device = DeviceSpec::parse("cpu");
    o.photons = 20000;
    o.radius = frac * s.radius;
    Solution sol = solve(s, o);
    for (size_t v = 0; v < sol.mesh.size(); ++v)
      for (int c = 0; c < 3; ++c) {
        ASSERT_TRUE(std::isfinite(sol.irradiance[v][c])) << "r/R " << frac << " vertex " << v;
        ASSERT_GE(sol.irradiance[v][c], 0.0);
      }
    // The plain estimator's counts against the oracle (ties within a few ulps of the scene).
    Tracer tracer(s);
    const Segments segs = test::trace_photons(tracer, 20000);
    for (const Segment& g : segs) ASSERT_TRUE(std::isfinite(g.o[0] + g.d[0] + g.w[0])) << "NaN in a segment";
    auto cpu = make_cpu_estimator();
    const float r = o.radius, eps = plane_tolerance(r, s.radius);
    SampleMesh m = build_sample_mesh(s);
    test::PerVertex got = test::run_backend(*cpu, s, m, segs, r, eps);
    for (size_t v = 0; v < m.size(); ++v) {
      oracle::VertexResult ref = test::oracle_at(m, v, segs, r, eps, 1e-6 * s.radius);
      ASSERT_LE(std::abs(int(got.hits[v]) - ref.hits), ref.ambiguous) << "r/R " << frac << " vertex " << v;
    }
  }
}

TEST(Stability, CompensatedSumsKeepHundredMillionTinyWeights) {
  TpSum s{{0, 0, 0}, {0, 0, 0}};
  for (int i = 0; i < 100000000; ++i) tp_sum_add(&s, 0, 1e-8f);
  // A plain float sum would stall near 0.125 (where 1e-8 falls below half an ulp).
  EXPECT_NEAR(s.s[0], 1.0, 1e-6);
}

TEST(Stability, SameSeedSameOutputForAnyThreadCountAndPasses) {
  auto dir = test::scratch_dir("determinism");
  const std::string cb = test::source_dir() + "/scenes/cornell-box.obj";
  LoadResult lr = load_obj(cb);
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.photons = 100000;
  auto ply = [&](int threads, int passes) {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, threads);
    Options p = o;
    p.passes = passes;
    Solution s = solve(lr.scene, p);
    auto path = dir / ("t" + std::to_string(threads) + "p" + std::to_string(passes) + ".ply");
    write_ply(path.string(), lr.scene, s, false);
    std::ifstream f(path, std::ios::binary);
    return std::make_pair(std::string(std::istreambuf_iterator<char>(f), {}), s);
  };
  auto [one, s1] = ply(1, 1);
  auto [two, s2] = ply(2, 1);
  EXPECT_TRUE(one == two) << "PLY differs between 1 and 2 threads";
  auto [four, s4] = ply(2, 4);
  for (size_t v = 0; v < s1.mesh.size(); ++v)
    for (int c = 0; c < 3; ++c)
      ASSERT_NEAR(s4.irradiance[v][c], s1.irradiance[v][c], 1e-6 * s1.irradiance[v][c] + 1e-30) << "vertex " << v;
  EXPECT_EQ(s4.hits, s1.hits);
}

TEST(Stability, InterruptedRunLeavesNoOutput) {
  auto dir = test::scratch_dir("interrupt");
  auto out = dir / "big.ply";
  pid_t pid = fork();
  if (pid == 0) {
    execl(TPDE_CLI, TPDE_CLI, "--device", "cpu", "-q", "--photons", "200000000",
          (test::source_dir() + "/scenes/cornell-box.obj").c_str(), "-o", out.c_str(), (char*)nullptr);
    _exit(127);
  }
  usleep(1500 * 1000);
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_NE(WEXITSTATUS(status), 0);
  EXPECT_FALSE(std::filesystem::exists(out));
  for (const auto& e : std::filesystem::directory_iterator(dir)) ADD_FAILURE() << "left behind: " << e.path();
}
