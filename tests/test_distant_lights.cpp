// The sky and the sun against exact answers, on the CPU and on PoCL: an open black floor with a
// black square hovering over it. Under a sky of radiance L the floor's irradiance is pi L minus
// Lambert's formula for the square (the sky it hides); under a sun, E_sun cos(theta) where the
// whole disc is lit and exactly nothing in the umbra. Tolerances from photon counts
// (accuracy_check.h): every photon carries the same power phi here (the floor and square are
// black, and sources are chosen in proportion to their power), so a vertex's count K is
// Poisson-like with mean E_ref A / phi. phi is read from the solution (E A / K, the same at every
// vertex) and is not assumed: a wrong power shows as counts that disagree with E_ref A / phi.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>

#include "accuracy_check.h"
#include "test_util.h"
#include "testkit/scene_gen.h"
#include "trace/tracer.h"

using namespace tpde;

namespace {

struct Solved {
  LoadResult lr;
  Solution sol;
  double phi = 0;  // power per photon, from the solution (checked to be the same everywhere)
};

Solved solve_with(const std::string& obj, const std::string& device, void (*lights)(Options&)) {
  Solved r{load_obj(obj), {}, 0};
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.device = DeviceSpec::parse(device);
  o.photons = 1000000;
  o.radius = 0.05f;
  lights(o);
  r.sol = solve(r.lr.scene, o);
  for (size_t v = 0; v < r.sol.mesh.size(); ++v)
    if (r.sol.hits[v] > 0) {
      const double phi = r.sol.irradiance[v][0] * r.sol.disc_area[v] / double(r.sol.hits[v]);
      if (r.phi == 0) r.phi = phi;
      EXPECT_NEAR(phi, r.phi, 1e-5 * r.phi) << "every photon carries the same power";
    }
  return r;
}

P3 world(const Solved& s, size_t v) {
  const float3 p = s.sol.mesh.pos[v];
  return {p.x + s.lr.scene.offset[0], p.y + s.lr.scene.offset[1], p.z + s.lr.scene.offset[2]};
}

class Daylight : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (GetParam() == "pocl") TPDE_SKIP_WITHOUT_POCL();
  }
};

}  // namespace

TEST_P(Daylight, SkyOverASquareIsPiLMinusLambert) {
  auto dir = test::scratch_dir("sky");
  SquareOverFloor sq;  // floor 2 x 2, square 0.5 at height 0.5
  write_square_over_floor((dir / "sq.obj").string(), sq);
  const Solved s = solve_with((dir / "sq.obj").string(), GetParam(), [](Options& o) { o.sky = {1.f, 1.f, 1.f}; });
  EXPECT_EQ(s.sol.stats.channels, 1);
  const double a = sq.square / 2, h = sq.height, r = 0.05;
  const std::vector<P3> square{{-a, h, -a}, {-a, h, a}, {a, h, a}, {a, h, -a}};
  test::PoissonCheck check;
  for (size_t v = 0; v < s.sol.mesh.size(); ++v) {
    const P3 x = world(s, v);
    if (std::fabs(x[1]) > 1e-6) continue;  // the square's vertices
    const double ref = M_PI - disc_average_lambert(square, x, r, 1.0);
    check.add(double(s.sol.hits[v]), ref * s.sol.disc_area[v] / s.phi);
  }
  check.finish(400);
  EXPECT_EQ(s.sol.stats.distant_photons, 1000000u);
  EXPECT_GT(s.sol.stats.distant_missed_photons, 0u) << "the start disc covers the whole bounding sphere";
}

TEST_P(Daylight, SunLightsAtCosThetaAndLeavesTheUmbraBlack) {
  auto dir = test::scratch_dir("sun");
  SquareOverFloor sq;
  write_square_over_floor((dir / "sq.obj").string(), sq);
  const Solved s = solve_with((dir / "sq.obj").string(), GetParam(), [](Options& o) {
    o.sun = Sun{{0.4f, 1.f, 0.25f}, {1.f, 1.f, 1.f}, 0.53f};
  });
  const double len = std::sqrt(0.4 * 0.4 + 1 + 0.25 * 0.25), sx = 0.4 / len, sy = 1 / len, sz = 0.25 / len;
  // The disc's centre seen along the sun's axis at the square's height; the square's shadow is
  // the square moved by -h tan(theta). Wholly lit or wholly in the umbra: farther than r from
  // the shadow's edge, plus 0.01 for the sun's half-angle (0.27 degrees: 0.003 at h = 0.5).
  const double a = sq.square / 2, h = sq.height, margin = 0.05 + 0.01;
  test::PoissonCheck lit;
  int umbra = 0;
  for (size_t v = 0; v < s.sol.mesh.size(); ++v) {
    const P3 x = world(s, v);
    if (std::fabs(x[1]) > 1e-6) continue;
    const double px = x[0] + sx * h / sy, pz = x[2] + sz * h / sy;
    const double inside = std::min(a - std::fabs(px), a - std::fabs(pz));  // > 0 inside the square
    if (inside > margin) {
      EXPECT_EQ(s.sol.hits[v], 0u) << "umbra at " << x[0] << ", " << x[2];
      ++umbra;
    } else if (inside < -margin) {
      lit.add(double(s.sol.hits[v]), sy * s.sol.disc_area[v] / s.phi);
    }
  }
  EXPECT_GE(umbra, 9);
  lit.finish(300);
}

INSTANTIATE_TEST_SUITE_P(CpuAndPocl, Daylight, ::testing::Values("cpu", "pocl"),
                         [](const auto& info) { return info.param; });

// A sky and a lamp together: sources are chosen in proportion to their power, so every photon
// still carries the same power, and the floor sees the lamp (Lambert) plus the sky the lamp's
// quad does not hide.
TEST(Daylight, SkyAndLampShareThePhotonsByPower) {
  auto dir = test::scratch_dir("sky-lamp");
  LightOverFloor lf;  // lamp 0.5 x 0.5 at height 0.5, radiance 1, facing down; black floor
  write_light_over_floor((dir / "lf.obj").string(), lf);
  const Solved s = solve_with((dir / "lf.obj").string(), "cpu", [](Options& o) { o.sky = {0.5f, 0.5f, 0.5f}; });
  const double a = lf.light_size / 2, h = lf.height;
  const std::vector<P3> lamp{{-a, h, -a}, {-a, h, a}, {a, h, a}, {a, h, -a}};
  test::PoissonCheck check;
  for (size_t v = 0; v < s.sol.mesh.size(); ++v) {
    const P3 x = world(s, v);
    if (std::fabs(x[1]) > 1e-6) continue;
    const double ref =
        disc_average_lambert(lamp, x, 0.05, 1.0) + 0.5 * (M_PI - disc_average_lambert(lamp, x, 0.05, 1.0));
    check.add(double(s.sol.hits[v]), ref * s.sol.disc_area[v] / s.phi);
  }
  check.finish(200);
  EXPECT_GT(s.sol.stats.local_segments, 0u);
  EXPECT_GT(s.sol.stats.distant_photons, 0u);
}

// The same photons whatever the thread count or pass split, with a lamp, a sky and a sun.
TEST(Daylight, TracingIsBitwiseIdenticalForThreadsAndPasses) {
  auto dir = test::scratch_dir("sky-rng");
  write_cornell_box((dir / "cb.obj").string(), 60.0);
  LoadResult lr = load_obj((dir / "cb.obj").string());
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.sky = {0.2f, 0.3f, 0.4f};
  o.sun = Sun{{1.f, 2.f, -3.f}, {50.f, 40.f, 30.f}, 0.53f};
  Tracer tracer(lr.scene, distant_lights(o));
  TraceConfig cfg;
  cfg.seed = 3;
  cfg.count = cfg.total_photons = 20000;
  Segments one, two, split;
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
    tracer.trace(cfg, one);
  }
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 2);
    tracer.trace(cfg, two);
  }
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(0, std::memcmp(one.data(), two.data(), one.size() * sizeof(Segment)));
  TraceConfig a = cfg, b = cfg;
  a.count = 7000;
  b.first_photon = 7000;
  b.count = 13000;
  tracer.trace(a, split);
  tracer.trace(b, split);
  ASSERT_EQ(split.size(), one.size());
  EXPECT_EQ(0, std::memcmp(split.data(), one.data(), one.size() * sizeof(Segment)));
  size_t distant = 0;
  for (const Segment& s : one) distant += s.origin_tri == kNoTri;
  EXPECT_GT(distant, 1000u) << "the sky and sun took part";
}

// A sky around a zenith other than +y (--up): over a bare black floor (normal n = +y) a uniform
// sky of radiance L over the hemisphere around u gives E = pi L (1 + cos a) / 2, a the angle
// between n and u (the tilted plane's sky view factor; integrate cos over the lune n.w > 0,
// u.w > 0). u = (0, 1, 1) (a = 45 degrees, not of unit length) and (1, 0, 0) (a = 90: half the
// default's pi L): an --up read as +y, or not normalised, reads pi L at every vertex.
TEST(Daylight, ASkyAroundAnotherZenithLightsTheFloorByItsViewFactor) {
  auto dir = test::scratch_dir("sky-up");
  std::string obj = "mtllib f.mtl\nusemtl black\n";
  const int n = 20;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      obj += "v " + std::to_string(-1 + 2.0 * j / n) + " 0 " + std::to_string(-1 + 2.0 * i / n) + "\n";
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j + 1, b = a + 1, c = a + n + 2, d = a + n + 1;
      // Counter-clockwise seen from +y: the floor faces up.
      obj +=
          "f " + std::to_string(a) + " " + std::to_string(d) + " " + std::to_string(c) + " " + std::to_string(b) + "\n";
    }
  test::write_file(dir / "f.mtl", "newmtl black\nKd 0 0 0\n");
  test::write_file(dir / "floor.obj", obj);
  struct Up {
    std::array<float, 3> u;
    double cos_a;
  };
  for (const Up& up : {Up{{0.f, 1.f, 1.f}, 1 / std::sqrt(2.0)}, Up{{1.f, 0.f, 0.f}, 0.0}}) {
    static std::array<float, 3> zenith;
    zenith = up.u;
    const Solved s = solve_with((dir / "floor.obj").string(), "cpu", [](Options& o) {
      o.photons = 300000;
      o.sky = {1.f, 1.f, 1.f};
      o.up = zenith;
    });
    const double ref = M_PI * (1 + up.cos_a) / 2;
    test::PoissonCheck check;
    for (size_t v = 0; v < s.sol.mesh.size(); ++v) {
      ASSERT_GT(s.sol.mesh.nrm[v].y, 0.99f);
      check.add(double(s.sol.hits[v]), ref * s.sol.disc_area[v] / s.phi);
    }
    check.finish(400);
  }
}

namespace {

// The share of a sun's cos-weighted cone (half-angle alpha about +y, uniform radiance) that a
// floor point at x sees past a black half-plane x < 0 at height h: the directions w with
// w_x / w_y >= -x / h, by midpoint quadrature over the cone (theta, phi), in double.
double sun_share(double x, double alpha, double h) {
  const int nt = 200, np = 360;
  double seen = 0, all = 0;
  for (int i = 0; i < nt; ++i) {
    const double t = (i + 0.5) / nt * alpha, w = std::cos(t) * std::sin(t);
    for (int j = 0; j < np; ++j) {
      const double p = (j + 0.5) / np * 2 * M_PI;
      all += w;
      if (std::sin(t) * std::cos(p) / std::cos(t) >= -x / h) seen += w;
    }
  }
  return seen / all;
}

}  // namespace

// --sun-diameter sets the penumbra: a 10-degree sun over a black floor ([-0.5, 0.5]^2, 40 x 40
// quads) half shadowed by a black plate over x < 0 at h = 0.5 lights the floor by the visible
// share of its cone, from 1 at x >= h tan 5 deg (0.044) to 0 at x <= -0.044, averaged over each
// disc (r = 0.03; the chord's weight over the share, tabulated every 1e-4), Poisson check per
// vertex. A sun of the default 0.53 degrees (the diameter dropped) puts a step where 205
// vertices' discs expect a ramp: 60 of them fail.
TEST(Daylight, TheSunsDiameterSetsThePenumbra) {
  auto dir = test::scratch_dir("sun-penumbra");
  std::string obj = "mtllib f.mtl\nusemtl black\n";
  const int n = 40;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      obj += "v " + std::to_string(-0.5 + double(j) / n) + " 0 " + std::to_string(-0.5 + double(i) / n) + "\n";
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j + 1, b = a + 1, c = a + n + 2, d = a + n + 1;
      obj +=
          "f " + std::to_string(a) + " " + std::to_string(d) + " " + std::to_string(c) + " " + std::to_string(b) + "\n";
    }
  const int p = (n + 1) * (n + 1);
  obj += "v -0.7 0.5 -0.7\nv -0.7 0.5 0.7\nv 0 0.5 0.7\nv 0 0.5 -0.7\n";
  obj += "f " + std::to_string(p + 1) + " " + std::to_string(p + 2) + " " + std::to_string(p + 3) + " " +
         std::to_string(p + 4) + "\n";
  test::write_file(dir / "f.mtl", "newmtl black\nKd 0 0 0\n");
  test::write_file(dir / "penumbra.obj", obj);
  const double alpha = 5 * M_PI / 180, h = 0.5, r = 0.03, half = h * std::tan(alpha);
  const Solved s = solve_with((dir / "penumbra.obj").string(), "cpu", [](Options& o) {
    o.radius = 0.03;
    o.sun = Sun{{0.f, 1.f, 0.f}, {1.f, 1.f, 1.f}, 10.f};
  });
  const double step = 1e-4, lo = -half - 2 * step;
  std::vector<double> table;
  for (double x = lo; x <= half + 2 * step; x += step) table.push_back(sun_share(x, alpha, h));
  auto share = [&](double x) {
    if (x <= -half) return 0.0;
    if (x >= half) return 1.0;
    const double k = (x - lo) / step;
    const size_t i = size_t(k);
    return table[i] + (k - double(i)) * (table[i + 1] - table[i]);
  };
  test::PoissonCheck check;
  int partial = 0;
  for (size_t v = 0; v < s.sol.mesh.size(); ++v) {
    const P3 x = world(s, v);
    if (std::fabs(x[1]) > 1e-6) continue;  // the plate
    double ref = 0, weight = 0;
    for (int k = 0; k < 400; ++k) {
      const double u = (k + 0.5) / 400 * 2 * r - r, w = std::sqrt(r * r - u * u);
      ref += w * share(x[0] + u), weight += w;
    }
    ref /= weight;
    partial += ref > 0.01 && ref < 0.99;
    check.add(double(s.sol.hits[v]), ref * s.sol.disc_area[v] / s.phi);
  }
  check.finish(1000);
  std::printf("%d floor vertices in the penumbra's reach\n", partial);
  EXPECT_GT(partial, 150);
}
