// Numerical stability: the same scene far from the origin or at another scale gives the same
// answer; degenerate geometry and extreme radii give finite results that match the oracle;
// float accumulation does not lose many tiny weights; the same seed gives the same output for
// any thread count and (to rounding) any pass count; an interrupted run leaves nothing behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>
#include <tbb/task_scheduler_observer.h>
#include <unistd.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include <tpde/output.h>
#include <tpde/solution.h>
#include "estimate/moment_fit.h"
#include "estimate_helper.h"
#include "estimate_vertex.h"
#include "test_util.h"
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
// irradiance unchanged (for a fixed power it would scale as 1 / s^2). Translation by 10^6 alone
// gives exactly the same numbers (positions are read in double precision and recentred before they
// become floats); a scale changes only what rounding decides (see the loop).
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
    // A scaled scene's photons round differently: a crossing within a few ulps of a disc's rim or
    // plane can go either way, and moves its vertex by one crossing's share. So: translation
    // alone changes no bit; a scale changes few vertices, and those by little on the whole.
    double worst = 0, diff = 0, total = 0;
    size_t moved = 0;
    for (size_t v = 0; v < ref.mesh.size(); ++v)
      for (int c = 0; c < 3; ++c) {
        ASSERT_TRUE(std::isfinite(got.irradiance[v][c]));
        const double d = std::fabs(got.irradiance[v][c] - ref.irradiance[v][c]);
        worst = std::max(worst, d);
        diff += d, total += std::fabs(ref.irradiance[v][c]);
        moved += d > 1e-5 * emax;
      }
    if (s == 1.0) {
      EXPECT_EQ(worst, 0.0) << "translation " << t;
    } else {
      EXPECT_LE(diff, 2e-4 * total) << "scale " << s << " translation " << t;
      EXPECT_LE(moved, 3 * ref.mesh.size() / 100) << "scale " << s << " translation " << t;
      std::printf("scale %g translation %g: %zu of %zu values moved, mean difference %.2e of the mean\n", s, t, moved,
                  3 * ref.mesh.size(), diff / total);
    }
  }
}

TEST(Stability, DegenerateGeometryAndExtremeRadiiStayFiniteAndMatchTheOracle) {
  auto dir = test::scratch_dir("degenerate");
  // A closed box whose light lies in the ceiling's plane, plus a duplicated face, a sliver
  // (1e-7 wide), a zero-area triangle and a quad whose diagonal is a hair from collinear.
  test::write_file(dir / "d.mtl", "newmtl w\nKd 0.7 0.7 0.7\nnewmtl lamp\nKd 0.5 0.5 0.5\nKe 5 5 5\n");
  std::string obj =
      "mtllib d.mtl\n"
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
    o.direct = Direct::Photons;  // the disc estimator alone, every bounce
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
    const float r = o.radius, eps = plane_tolerance(r);
    SampleMesh m = build_sample_mesh(s);
    test::PerVertex got = test::run_backend(*cpu, s, m, segs, r);
    for (size_t v = 0; v < m.size(); ++v) {
      oracle::VertexResult ref = test::oracle_at(m, v, segs, r, eps, 1e-6 * s.radius);
      ASSERT_LE(std::abs(int(got.hits[v]) - ref.hits), ref.ambiguous) << "r/R " << frac << " vertex " << v;
    }
  }
}

// Tolerances are local (issue 12): a 0.01-unit black square under a 0.01-unit light, over a
// black ground plane 1e7 units wide. With tolerances relative to the scene's radius (plane
// tolerance 76 units, tnear 7) every photon skipped the square and it read 0. Its irradiance must
// match Lambert's formula averaged over each disc (about 1000 crossings per vertex: 3% noise).
TEST(Stability, ASmallObjectOverAHugePlaneIsSeen) {
  auto dir = test::scratch_dir("huge-plane");
  test::write_file(dir / "h.mtl", "newmtl black\nKd 0 0 0\nnewmtl lamp\nKd 0 0 0\nKe 1 1 1\n");
  std::ostringstream o;
  o << "mtllib h.mtl\ng ground\nusemtl black\nv -5e6 0 -5e6\nv 5e6 0 -5e6\nv 5e6 0 5e6\nv -5e6 0 5e6\nf 1 4 3 2\n"
    << "g light\nusemtl lamp\nv -0.005 0.011 -0.005\nv 0.005 0.011 -0.005\nv 0.005 0.011 0.005\nv -0.005 0.011 0.005\n"
    << "f 5 6 7 8\ng square\nusemtl black\n";
  const int n = 4;  // n x n quads
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) o << "v " << 0.01 * i / n - 0.005 << " 0.001 " << 0.01 * j / n - 0.005 << "\n";
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = 9 + j * (n + 1) + i;
      o << "f " << a << " " << a + n + 1 << " " << a + n + 2 << " " << a + 1 << "\n";
    }
  const LoadResult lr = load_obj(test::write_file(dir / "h.obj", o.str()));
  Options opt;
  opt.direct = Direct::Photons;  // the disc estimator alone, every bounce
  opt.refine = Refine::None;     // at the 25 vertices as written
  opt.device = DeviceSpec::parse("cpu");
  opt.photons = 200000;
  opt.radius = 0.001;
  const Solution sol = solve(lr.scene, opt);
  const std::vector<P3> light = {
      {-0.005, 0.011, -0.005}, {0.005, 0.011, -0.005}, {0.005, 0.011, 0.005}, {-0.005, 0.011, 0.005}};
  // Every crossing carries phi = pi L A_light / N, so a disc expecting lambda = E A / phi
  // crossings reads E within E / sqrt(lambda); the discs (r = 0.001, 0.0025 apart) do not overlap,
  // so the 25 vertices' errors are independent: 5 sigma of the sum is about 3%.
  const double phi = M_PI * 1.0 * 1e-4 / double(opt.photons);
  double got = 0, want = 0, var = 0;
  int vertices = 0;
  for (size_t v = 0; v < sol.mesh.size(); ++v) {
    const P3 x{sol.mesh.pos[v].x + lr.scene.offset[0], sol.mesh.pos[v].y + lr.scene.offset[1],
               sol.mesh.pos[v].z + lr.scene.offset[2]};
    if (std::fabs(x[1] - 0.001) > 1e-6) continue;  // the square's vertices
    const double e = disc_average_lambert(light, x, opt.radius, 1.0);
    got += sol.irradiance[v][0];
    want += e;
    var += e * phi / sol.disc_area[v];  // E^2 / lambda
    ++vertices;
  }
  ASSERT_EQ(vertices, (n + 1) * (n + 1));
  std::printf("the square: sum of E %.5g against %.5g, sigma %.3g (%.2f sigma)\n", got, want, std::sqrt(var),
              (got - want) / std::sqrt(var));
  EXPECT_NEAR(got, want, 5 * std::sqrt(var)) << "the square's irradiance";
  // The light faces the ground: a photon that escapes went through the square or the ground.
  EXPECT_EQ(sol.stats.escaped_segments, 0u);
}

// Emission is linear: scaling Ke scales every irradiance by exactly as much, from 1e-36 (photon
// powers once fell into float denormals there) to 1e37 (they once overflowed for large emitters);
// a radiosity beyond the PLY's floats is refused instead of written as inf.
TEST(Stability, EmissionScaleChangesOnlyTheUnits) {
  auto dir = test::scratch_dir("emission");
  auto irradiance = [&](double ke) {
    LightOverFloor lf;
    lf.radiance = ke;
    lf.floor_size = 2e3;  // large areas: pi Ke A once overflowed a float for Ke near 1e37
    lf.light_size = 500;
    lf.height = 500;
    const std::string obj = (dir / ("k" + std::to_string(std::log10(ke)) + ".obj")).string();
    write_light_over_floor(obj, lf);
    const LoadResult lr = load_obj(obj);
    Options o;
    o.direct = Direct::Photons;  // the disc estimator alone, every bounce
    o.device = DeviceSpec::parse("cpu");
    o.photons = 20000;
    return std::make_pair(solve(lr.scene, o).irradiance, double(lr.scene.materials[1].ke[0]));
  };
  const auto [ref, one] = irradiance(1.0);
  for (double k : {1e-36, 1e37}) {
    const auto [got, ke] = irradiance(k);
    ASSERT_EQ(got.size(), ref.size());
    for (size_t v = 0; v < ref.size(); ++v)
      ASSERT_NEAR(got[v][0] / ke, ref[v][0] / one, 1e-9 * ref[v][0] + 1e-300) << "Ke " << k << " vertex " << v;
  }
  FurnaceBox fb;
  fb.radiance = 1e38;
  fb.reflectance = 0.9;  // E = pi Le / (1 - rho) = 3e39: more than a float holds
  write_furnace_box((dir / "hot.obj").string(), fb);
  const LoadResult lr = load_obj((dir / "hot.obj").string());
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.device = DeviceSpec::parse("cpu");
  o.photons = 2000;
  const Solution sol = solve(lr.scene, o);
  std::ostringstream ply;
  EXPECT_THROW(write_ply(ply, lr.scene, sol, false), std::runtime_error);
  EXPECT_TRUE(ply.str().empty()) << "nothing is written before the check";
}

// Convexity (which lets the tracer skip second hits) is judged at each mesh's own scale: a small
// V-shaped (concave) mesh in a large scene stays concave. Within 1e-5 of the scene's radius, as
// before, it counted as flat.
TEST(Stability, ConvexityIsJudgedAtEachMeshsOwnScale) {
  auto dir = test::scratch_dir("convexity");
  test::write_file(dir / "c.mtl", "newmtl w\nKd 0.5 0.5 0.5\nnewmtl lamp\nKd 0 0 0\nKe 1 1 1\n");
  const std::string obj =
      "mtllib c.mtl\ng floor\nusemtl w\nv -1e4 0 -1e4\nv 1e4 0 -1e4\nv 1e4 0 1e4\nv -1e4 0 1e4\nf 1 4 3 2\n"
      "g vee\nusemtl w\nv 0 0.01 0\nv 0.01 0.0099 0\nv 0 0.01 0.01\nv 0.01 0.0099 0.01\n"
      "v 0.02 0.01 0\nv 0.02 0.01 0.01\nf 5 7 8 6\nf 6 8 10 9\n"
      "g light\nusemtl lamp\nv 0 1 0\nv 1 1 0\nv 0 1 1\nf 11 12 13\n";
  const LoadResult lr = load_obj(test::write_file(dir / "c.obj", obj));
  Tracer tracer(lr.scene);
  EXPECT_EQ(tracer.convex_meshes(), 2u) << "the floor and the light are flat; the vee is not";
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
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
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
  // Float sums in another order: 1e-6 relative to the sums. A clipped disc's local-linear fit adds
  // terms of the plain mean's size (c0 S0 + cu S1u + cv S1v, each up to about kMaxFitVariance
  // times S0's share), which amplifies their rounding up to 2 kMaxFitVariance times the plain
  // mean; where the terms cancel (a fit near zero) that is far more than the result. The plain
  // mean is at most sqrt(hits) times its standard error (Cauchy-Schwarz, up to the factor
  // sqrt(1 - hits / photons) of the error's sq - sum^2 / N, negligible here), and the fit's
  // standard error is at least the plain one's (its variance factor is at least 1).
  for (size_t v = 0; v < s1.mesh.size(); ++v)
    for (int c = 0; c < 3; ++c) {
      const float whole = float(M_PI) * s1.disc_radius[v] * s1.disc_radius[v];
      const double e = std::fabs(s1.irradiance[v][c]);
      const double scale =
          s1.disc_area[v] < whole
              ? 2 * kMaxFitVariance * std::max(e, std::sqrt(double(s1.hits[v])) * s1.irradiance_stderr[v][c])
              : e;
      ASSERT_NEAR(s4.irradiance[v][c], s1.irradiance[v][c], 1e-6 * scale + 1e-30) << "vertex " << v;
    }
  EXPECT_EQ(s4.hits, s1.hits);
}

// SIGINT during the write phase: earlier results stay as they were and no temporary is left. The
// signal is sent when two of the run's temporaries exist at once, i.e. after one output is
// complete and while the next is being written: the moment a run that renames each output into
// place as soon as it is written would already have replaced the earlier PLY. The mesh is refined
// to 21 k vertices so that that moment (the ASCII PLY's writing, after the PNG's) lasts long
// enough to be seen by a poll every 0.5 ms even under the sanitizers, which the plain mesh's
// shorter write cannot promise on a loaded machine.
TEST(Stability, InterruptedRunLeavesNoOutput) {
  auto dir = test::scratch_dir("interrupt");
  const std::map<std::string, std::string> earlier = {
      {"out.ply", "earlier ply"}, {"out.png", "earlier png"}, {"out.json", "earlier json"}};
  for (const auto& [name, text] : earlier) test::write_file(dir / name, text);
  auto path = [&](const char* name) { return (dir / name).string(); };
  const std::string cb = test::source_dir() + "/scenes/cornell-box.obj";
  pid_t pid = fork();
  if (pid == 0) {
    execl(TPDE_CLI, TPDE_CLI, "--device", "cpu", "-q", "--photons", "20000", "--ascii", "--max-edge", "16", cb.c_str(),
          "-o", path("out.ply").c_str(), "--image", path("out.png").c_str(), "--size", "1600x1600", "--stats",
          path("out.json").c_str(), (char*)nullptr);
    _exit(127);
  }
  auto temporaries = [&] {
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir))
      n += earlier.count(e.path().filename().string()) == 0;
    return n;
  };
  int status = 0;
  bool sent = false;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (!sent && temporaries() >= 2) sent = kill(pid, SIGINT) == 0;
    usleep(500);
  }
  ASSERT_TRUE(sent) << "the run ended without two temporaries existing at once";
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGINT);
  for (const auto& [name, text] : earlier) EXPECT_EQ(test::slurp(dir / name), text) << name << " was replaced";
  EXPECT_EQ(temporaries(), 0) << "a temporary was left behind";
}

namespace {

// The threads that entered an arena while it was observed.
class ThreadCount : public tbb::task_scheduler_observer {
 public:
  explicit ThreadCount(tbb::task_arena& a) : tbb::task_scheduler_observer(a) { observe(true); }
  ~ThreadCount() override { observe(false); }
  void on_scheduler_entry(bool) override {
    std::lock_guard<std::mutex> lock(m_);
    ids_.insert(std::this_thread::get_id());
  }
  size_t count() {
    std::lock_guard<std::mutex> lock(m_);
    return ids_.size();
  }

 private:
  std::mutex m_;
  std::set<std::thread::id> ids_;
};

}  // namespace

// The CLI's defaults (shadow rays, the refinement, the contact splits) on the bundled Cornell box
// in arenas of 1, 2, 7 and 16 threads: the same PLY bytes, and the 7- and 16-thread runs really
// ran on more than one thread (an arena may hold more threads than the machine has cores, so
// this holds on a one-core runner too).
TEST(Stability, DefaultsGiveTheSameBytesOnOneTwoSevenAndSixteenThreads) {
  auto dir = test::scratch_dir("threads");
  const std::string cb = test::source_dir() + "/scenes/cornell-box.obj";
  const LoadResult lr = load_obj(cb);
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.photons = 50000;
  o.refine = Refine::Auto;
  std::string first;
  for (const int n : {1, 2, 7, 16}) {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, size_t(n));
    tbb::task_arena arena(n);
    ThreadCount threads(arena);
    Solution s;
    arena.execute([&] { s = solve(lr.scene, o); });
    const auto path = dir / ("t" + std::to_string(n) + ".ply");
    write_ply(path.string(), lr.scene, s, false);
    std::ifstream f(path, std::ios::binary);
    const std::string bytes(std::istreambuf_iterator<char>(f), {});
    std::printf("%d threads asked: %zu ran the solve\n", n, threads.count());
    if (n > 2) {
      EXPECT_GE(threads.count(), 2u) << n << " threads asked, the solve ran on " << threads.count();
    }
    if (first.empty()) {
      first = bytes;
    } else {
      EXPECT_TRUE(bytes == first) << "the PLY on " << n << " threads differs from the one on 1";
    }
  }
}
