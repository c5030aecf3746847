// The L1 spherical harmonics (--sh; solve/directional.h) against exact answers on an open black
// floor, on the CPU and on PoCL, from the discs' crossings (--direct photons) and from the shadow
// rays (--direct rays): a sun's L1 points at the sun, within its half-angle; a uniform sky's is
// 2/3 of E along the normal (the mean of the direction under cos(theta) weighting), within what
// the crossings or samples per vertex allow. The L0 term is the irradiance, and the outputs carry
// the coefficients (PLY, glTF) and read them back.
#include <gtest/gtest.h>

#include <tpde/load.h>
#include <tpde/output.h>
#include <tpde/solution.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <tuple>

#include "test_util.h"

using namespace tpde;

namespace {

// A black floor, 2 x 2 in 20 x 20 quads, facing up (or, `flipped`, wound to face down).
std::string open_floor(const std::string& name, bool flipped = false) {
  auto dir = test::scratch_dir(name);
  std::ostringstream obj;
  obj << "mtllib f.mtl\nusemtl black\n";
  const int n = 20;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) obj << "v " << -1 + 2.0 * i / n << " 0 " << -1 + 2.0 * j / n << "\n";
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i + 1;
      if (flipped)
        obj << "f " << a << " " << a + 1 << " " << a + n + 2 << " " << a + n + 1 << "\n";
      else
        obj << "f " << a << " " << a + n + 1 << " " << a + n + 2 << " " << a + 1 << "\n";  // counter-clockwise from +y
    }
  test::write_file(dir / "f.mtl", "newmtl black\nKd 0 0 0\n");
  test::write_file(dir / "f.obj", obj.str());
  return (dir / "f.obj").string();
}

// The floor's solve: `photons` on `device`, r = 0.1 (the floor's grid spacing), with the harmonics.
Options floor_options(const std::string& device, uint64_t photons) {
  Options o;
  o.device = DeviceSpec::parse(device);
  o.photons = photons;
  o.radius = 0.1f;
  o.sh = true;
  return o;
}

// Vertex v's L1 vector (x, y, z) in channel 0 (Solution::sh stores y, z, x).
std::array<double, 3> l1(const Solution& s, size_t v) { return {s.sh[v][3][0], s.sh[v][1][0], s.sh[v][2][0]}; }

double norm(const std::array<double, 3>& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

using Param = std::tuple<std::string, Direct>;

class Directional : public ::testing::TestWithParam<Param> {
 protected:
  void SetUp() override {
    if (std::get<0>(GetParam()) == "pocl") TPDE_SKIP_WITHOUT_POCL();
  }
  Solution solve_floor(const std::string& name, void (*lights)(Options&), bool flipped = false) {
    lr_ = load_obj(open_floor(name, flipped));
    Options o = floor_options(std::get<0>(GetParam()), 200000);
    o.direct = std::get<1>(GetParam());
    lights(o);
    Solution s = solve(lr_.scene, o);
    EXPECT_EQ(s.sh.size(), s.mesh.size());
    EXPECT_EQ(s.sh_back.size(), s.mesh.size());
    // k = 0 is the irradiance itself, and the L1 vector is never longer (a non-negative light),
    // on both sides.
    for (size_t v = 0; v < s.mesh.size(); ++v)
      for (int side = 0; side < 2; ++side)
        for (size_t c = 0; c < 3; ++c) {
          const Solution::Sh1& h = side ? s.sh_back[v] : s.sh[v];
          EXPECT_EQ(h[0][c], (side ? s.irradiance_back : s.irradiance)[v][c]) << "vertex " << v;
          const double len = std::sqrt(h[1][c] * h[1][c] + h[2][c] * h[2][c] + h[3][c] * h[3][c]);
          EXPECT_LE(len, h[0][c] * (1 + 1e-12) + 1e-300) << "vertex " << v;
        }
    return s;
  }
  LoadResult lr_;
};

std::string param_name(const ::testing::TestParamInfo<Param>& info) {
  return std::get<0>(info.param) + (std::get<1>(info.param) == Direct::Rays ? "Rays" : "Photons");
}

}  // namespace

// Every crossing and every sun sample comes from within the sun's cone (half-angle 0.265 degrees),
// so the mean direction is within it of the axis and at least cos(0.265 degrees) long.
TEST_P(Directional, ASunsL1PointsAtTheSun) {
  const Solution s = solve_floor("sh-sun", [](Options& o) { o.sun = Sun{{0.4f, 1.f, 0.25f}, {1.f, 1.f, 1.f}, 0.53f}; });
  const double len = std::sqrt(0.4 * 0.4 + 1 + 0.25 * 0.25);
  const std::array<double, 3> sun{0.4 / len, 1 / len, 0.25 / len};
  const double half = 0.265 * M_PI / 180;
  size_t lit = 0;
  double worst = 0;
  for (size_t v = 0; v < s.mesh.size(); ++v) {
    const double e = s.sh[v][0][0];
    if (!(e > 0)) continue;
    ++lit;
    const std::array<double, 3> d = l1(s, v);
    const double n = norm(d), c = (d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2]) / n;
    const double angle = std::acos(std::min(1.0, c));
    worst = std::max(worst, angle);
    EXPECT_LT(angle, half + 1e-4) << "vertex " << v;
    EXPECT_GT(n / e, std::cos(half) - 1e-5) << "vertex " << v;
    for (int k = 0; k < 4; ++k) EXPECT_EQ(s.sh_back[v][size_t(k)][0], 0.0) << "a one-sided floor has no back";
  }
  EXPECT_EQ(lit, s.mesh.size()) << "the sun lights the whole open floor";
  EXPECT_LT(worst, 1.0 * M_PI / 180) << "the issue's bound: 1 degree";
}

// A uniform sky: the crossings' (or the cosine samples') directions are cos(theta)-distributed
// about the normal, whose mean is (0, 2/3, 0), with per-direction standard deviations
// sqrt(1/18) along the normal and 1/2 across it. Per vertex within 5 of those over the
// square root of its crossings (photons) or samples (shadow rays, whose scrambled Sobol points
// spread less than independent ones).
TEST_P(Directional, AUniformSkysL1IsTwoThirdsOfEAlongTheNormal) {
  const Solution s = solve_floor("sh-sky", [](Options& o) { o.sky = {1.f, 1.f, 1.f}; });
  const bool rays = std::get<1>(GetParam()) == Direct::Rays;
  double mean_y = 0;
  size_t counted = 0;
  for (size_t v = 0; v < s.mesh.size(); ++v) {
    const double e = s.sh[v][0][0];
    ASSERT_GT(e, 0) << "vertex " << v;
    const double k = rays ? double(s.stats.direct_samples) / double(s.mesh.size()) : double(s.hits[v]);
    ASSERT_GT(k, 15) << "vertex " << v;
    const std::array<double, 3> m = l1(s, v);
    EXPECT_NEAR(m[1] / e, 2.0 / 3.0, 5 * std::sqrt(1.0 / 18 / k)) << "vertex " << v;
    EXPECT_NEAR(m[0] / e, 0.0, 5 * 0.5 / std::sqrt(k)) << "vertex " << v;
    EXPECT_NEAR(m[2] / e, 0.0, 5 * 0.5 / std::sqrt(k)) << "vertex " << v;
    mean_y += m[1] / e, ++counted;
  }
  // Over the floor: neighbouring discs share crossings (r = 0.1 on a 0.1 grid: about 3 apiece), so
  // the mean's spread is that of a third as many vertices.
  mean_y /= double(counted);
  const double per = rays ? double(s.stats.direct_samples) / double(counted) : double(s.stats.hits) / double(counted);
  EXPECT_NEAR(mean_y, 2.0 / 3.0, 5 * std::sqrt(1.0 / 18 / per / (double(counted) / 3))) << "the floor's mean";
}

// A floor wound to face down, under the sun: its light arrives on the back sides, whose L1 points at
// the sun as a front's does; the fronts read nothing.
TEST_P(Directional, ABackSidesL1PointsAtTheSunToo) {
  const Solution s = solve_floor(
      "sh-sun-back",
      [](Options& o) {
        o.sun = Sun{{0.4f, 1.f, 0.25f}, {1.f, 1.f, 1.f}, 0.53f};
      },
      true);
  const double len = std::sqrt(0.4 * 0.4 + 1 + 0.25 * 0.25);
  const std::array<double, 3> sun{0.4 / len, 1 / len, 0.25 / len};
  size_t lit = 0;
  for (size_t v = 0; v < s.mesh.size(); ++v) {
    ASSERT_EQ(s.two_sided[v], 1) << "the sun reaches the floor from behind: its back is estimated";
    EXPECT_EQ(s.sh[v][0][0], 0.0) << "vertex " << v << ": the front faces away from the sun";
    const double e = s.sh_back[v][0][0];
    if (!(e > 0)) continue;
    ++lit;
    const std::array<double, 3> d = {s.sh_back[v][3][0], s.sh_back[v][1][0], s.sh_back[v][2][0]};
    const double c = (d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2]) / norm(d);
    EXPECT_LT(std::acos(std::min(1.0, c)), 0.265 * M_PI / 180 + 1e-4) << "vertex " << v;
    EXPECT_GT(norm(d) / e, std::cos(0.265 * M_PI / 180) - 1e-5) << "vertex " << v;
  }
  EXPECT_EQ(lit, s.mesh.size());
}

INSTANTIATE_TEST_SUITE_P(DevicesAndDirect, Directional,
                         ::testing::Combine(::testing::Values("cpu", "pocl"),
                                            ::testing::Values(Direct::Photons, Direct::Rays)),
                         param_name);

// The coefficients go to the PLY (sh1_*, back_sh1_*) and the glTF (_SH1_0 .. 3) and come back
// as written; a result without them reads none.
TEST(Directional, OutputsCarryTheCoefficients) {
  const LoadResult lr = load_obj(open_floor("sh-out"));
  Options o = floor_options("cpu", 20000);
  o.sky = {1.f, 0.5f, 0.25f};
  const Solution s = solve(lr.scene, o);
  const auto dir = test::scratch_dir("sh-out");
  for (const char* ext : {".ply", ".glb"}) {
    const std::string path = (dir / (std::string("r") + ext)).string();
    if (std::string(ext) == ".ply")
      write_ply(path, lr.scene, s, false, 0);
    else {
      std::ofstream out(path, std::ios::binary);
      write_gltf(out, lr.scene, s, true, 0);
    }
    const SavedResult back = read_result(path);
    ASSERT_EQ(back.solution.sh.size(), s.mesh.size()) << ext;
    ASSERT_EQ(back.solution.sh_back.size(), s.mesh.size()) << ext;
    for (size_t v = 0; v < s.mesh.size(); ++v)
      for (size_t k = 0; k < 4; ++k)
        for (size_t c = 0; c < 3; ++c)
          ASSERT_EQ(back.solution.sh[v][k][c], double(float(s.sh[v][k][c]))) << ext << " vertex " << v;
  }
  Options plain = o;
  plain.sh = false;
  const Solution p = solve(lr.scene, plain);
  EXPECT_TRUE(p.sh.empty());
  const std::string path = (dir / "plain.ply").string();
  write_ply(path, lr.scene, p, false, 0);
  EXPECT_TRUE(read_result(path).solution.sh.empty());
  EXPECT_EQ(test::slurp(path).find("sh1_"), std::string::npos);
}

// --image-quantity direction: a sunlit open floor shows the sun's direction, (x, y, z) mapped from
// [-1, 1] to [0, 1], at every pixel that sees it; a result without the harmonics is refused, and
// so is the flag without --sh, before any solve.
TEST(Directional, TheDirectionImageShowsWhereTheLightComesFrom) {
  const LoadResult lr = load_obj(open_floor("sh-image"));
  Options o = floor_options("cpu", 50000);
  o.sun = Sun{{0.4f, 1.f, 0.25f}, {1.f, 1.f, 1.f}, 0.53f};
  const Solution s = solve(lr.scene, o);
  RenderOptions ro;
  ro.width = 64, ro.height = 48;
  ro.quantity = RenderOptions::Quantity::Direction;
  ro.linear = true;
  ro.camera = parse_camera("0,3,0.5;0,0,0;0,1,0;40");  // looking down on the floor
  const Image img = render_image(lr.scene, s, ro);
  EXPECT_EQ(img.exposure, 1.0);
  const double len = std::sqrt(0.4 * 0.4 + 1 + 0.25 * 0.25);
  const double want[3] = {0.5 + 0.2 / len, 0.5 + 0.5 / len, 0.5 + 0.125 / len};
  // Pixels whose 3 x 3 neighbourhood all sees the floor (at its silhouette the supersamples mix in
  // the black beyond it).
  auto floor_at = [&](int x, int y) { return img.linear[3 * (size_t(y) * size_t(img.width) + size_t(x)) + 1] > 0.f; };
  size_t seen = 0;
  for (int y = 1; y + 1 < img.height; ++y)
    for (int x = 1; x + 1 < img.width; ++x) {
      bool inside = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) inside = inside && floor_at(x + dx, y + dy);
      if (!inside) continue;
      ++seen;
      const size_t px = size_t(y) * size_t(img.width) + size_t(x);
      for (int a = 0; a < 3; ++a)
        ASSERT_NEAR(img.linear[3 * px + a], want[a], 0.01) << "pixel " << x << ", " << y << " axis " << a;
    }
  EXPECT_GT(seen, img.linear.size() / 3 / 2) << "the floor fills most of the view";
  Options plain = o;
  plain.sh = false;
  const Solution p = solve(lr.scene, plain);
  EXPECT_THROW(render_image(lr.scene, p, ro), OptionError);
  const auto r = test::run_cli("--image-quantity direction --image x.png " + open_floor("sh-image-cli"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--image-quantity: direction needs --sh"), std::string::npos) << r.output;
}
