// What a render shows, pixel by pixel, against closed forms: a camera looking straight down on a
// floor sees each pixel's centre at a point that is affine in the pixel (constant depth), so
// the 2 x 2 supersampling of a field linear over the floor averages to the field at the centre.
// The solution's values are replaced by linear fields (its mesh and materials kept), so the
// expected linear EXR value is the field at the pixel's point over pi, by plain vector algebra
// and no ray tracing: B/pi barycentrically interpolated, E/pi with --image-quantity irradiance,
// a map_Kd texture's bilinear, wrapping value times E/pi at the pixel, a thin pane's transmitted
// fraction times what lies behind it, and the sky's radiance above the horizon of `up`.
#include <gtest/gtest.h>
#include <stb/stb_image_write.h>

#include <cmath>
#include <functional>

#include <tpde/output.h>
#include <tpde/solution.h>

#include "test_util.h"

using namespace tpde;

namespace {

constexpr int kSize = 48;
constexpr double kH = 2;  // the eye's height over the floor

// The floor y = 0, [-1, 1]^2 in 12 x 12 quads facing up, with texture coordinates u = (x + 1) / 4,
// v = 0.5; a pane at y = 0.5 over x in [0, 1] when `pane`.
std::string floor_obj(const std::string& material, bool pane) {
  std::string obj = "mtllib s.mtl\nusemtl " + material + "\n";
  const int n = 12;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const double x = -1 + 2.0 * j / n, z = -1 + 2.0 * i / n;
      obj += "v " + std::to_string(x) + " 0 " + std::to_string(z) + "\nvt " + std::to_string((x + 1) / 4) + " 0.5\n";
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j + 1, b = a + 1, c = a + n + 2, d = a + n + 1;
      auto c2 = [](int k) { return std::to_string(k) + "/" + std::to_string(k); };
      obj += "f " + c2(a) + " " + c2(d) + " " + c2(c) + " " + c2(b) + "\n";
    }
  if (pane) {
    const int base = (n + 1) * (n + 1);
    obj += "usemtl glass\nv 0 0.5 -1.5\nv 0 0.5 1.5\nv 1.5 0.5 1.5\nv 1.5 0.5 -1.5\n";
    obj += "f " + std::to_string(base + 1) + " " + std::to_string(base + 2) + " " + std::to_string(base + 3) + " " +
           std::to_string(base + 4) + "\n";
  }
  return obj;
}

struct Rendered {
  LoadResult lr;
  Solution sol;
};

// Solved under a sky (any light will do: the values are replaced), then each vertex given the
// fields: radiosity g and irradiance f on the floor (both sides), 0 on the pane.
Rendered solved(const std::filesystem::path& dir, const std::string& material, bool pane,
                const std::function<double(double, double)>& g, const std::function<double(double, double)>& f) {
  test::write_file(dir / "s.mtl",
                   "newmtl grey\nKd 0.5 0.5 0.5\n"
                   "newmtl textured\nKd 0.8 0.8 0.8\nmap_Kd ramp.png\n"
                   "newmtl glass\nKd 0 0 0\nTf 0.5 0.5 0.5\nillum 6\n");
  const uint8_t ramp[6] = {0, 0, 0, 255, 255, 255};  // black | white
  EXPECT_NE(stbi_write_png((dir / "ramp.png").c_str(), 2, 1, 3, ramp, 6), 0);
  test::write_file(dir / "s.obj", floor_obj(material, pane));
  Rendered r{load_obj((dir / "s.obj").string()), {}};
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.direct = Direct::Photons;
  o.photons = 2000;
  o.radius = 0.1;
  o.sky = {1.f, 1.f, 1.f};
  r.sol = solve(r.lr.scene, o);
  for (size_t v = 0; v < r.sol.mesh.size(); ++v) {
    const double x = r.sol.mesh.pos[v].x + r.lr.scene.offset[0], y = r.sol.mesh.pos[v].y + r.lr.scene.offset[1],
                 z = r.sol.mesh.pos[v].z + r.lr.scene.offset[2];
    const bool on_floor = std::fabs(y) < 1e-6;
    for (int c = 0; c < 3; ++c) {
      r.sol.radiosity[v][c] = r.sol.radiosity_back[v][c] = on_floor ? g(x, z) : 0.0;
      r.sol.irradiance[v][c] = r.sol.irradiance_back[v][c] = on_floor ? f(x, z) : 0.0;
    }
  }
  return r;
}

Camera looking_down() { return Camera{{0.f, float(kH), 0.f}, {0.f, 0.f, 0.f}, {0.f, 0.f, -1.f}, 40.f}; }

RenderOptions linear_options(const Camera& cam) {
  RenderOptions ro;
  ro.width = ro.height = kSize;
  ro.exposure = 1;
  ro.linear = true;
  ro.camera = cam;
  return ro;
}

// The floor point a pixel's centre sees from looking_down(): the pinhole camera's ray
// eye + t (fwd + right sx tan(fov/2) aspect + up sy tan(fov/2)) at y = 0, by hand.
std::array<double, 2> floor_point(int px, int py) {
  const double th = std::tan(20.0 * M_PI / 180), sx = (px + 0.5) / kSize * 2 - 1, sy = 1 - (py + 0.5) / kSize * 2;
  // fwd = -y, right = fwd x up = +x, the image's up = right x fwd = -z.
  const double dx = sx * th, dy = -1, dz = -sy * th, t = kH / -dy;
  return {t * dx, t * dz};
}

// Within float rounding of positions, barycentric weights and the stored values.
void expect_pixels(const Image& img, const std::function<double(double, double, int)>& expected, const char* what) {
  ASSERT_EQ(img.linear.size(), size_t(kSize) * kSize * 3);
  const double pixel = 2 * kH * std::tan(20.0 * M_PI / 180) / kSize;
  int checked = 0;
  double worst = 0;
  for (int py = 0; py < kSize; ++py)
    for (int px = 0; px < kSize; ++px) {
      const auto [x, z] = floor_point(px, py);
      if (std::fabs(x) < 1.5 * pixel) continue;  // the pane's edge and the texture's kink lie at x = 0
      const double want = expected(x, z, px);
      for (int c = 0; c < 3; ++c) {
        const double got = img.linear[(size_t(py) * kSize + px) * 3 + c];
        worst = std::max(worst, std::fabs(got - want));
        ASSERT_NEAR(got, want, 1e-4 * (1 + std::fabs(want))) << what << " at pixel " << px << ", " << py;
      }
      ++checked;
    }
  EXPECT_GT(checked, kSize * kSize * 9 / 10);
  std::printf("%s: %d pixels, worst |error| %.2e\n", what, checked, worst);
}

double g_field(double x, double z) { return 1 + 0.3 * x + 0.2 * z; }
double f_field(double x, double z) { return 2 - 0.4 * x + 0.1 * z; }

}  // namespace

// B/pi interpolated (and E/pi with --image-quantity irradiance); behind the pane (x > 0) its
// transmitted half of it, the pane itself adding its own B/pi (0 here).
TEST(ImageContent, RadiosityIrradianceAndGlassAreTheFieldsAtEachPixel) {
  auto dir = test::scratch_dir("image-fields");
  const Rendered r = solved(dir, "grey", true, g_field, f_field);
  RenderOptions ro = linear_options(looking_down());
  const Image b = render_image(r.lr.scene, r.sol, ro);
  expect_pixels(
      b, [](double x, double z, int) { return (x > 0 ? 0.5 : 1.0) * g_field(x, z) / M_PI; }, "B/pi");
  ro.quantity = RenderOptions::Quantity::Irradiance;
  const Image e = render_image(r.lr.scene, r.sol, ro);
  expect_pixels(
      e, [](double x, double z, int) { return (x > 0 ? 0.5 : 1.0) * f_field(x, z) / M_PI; }, "E/pi");
}

// A textured floor shows rho(u) E / pi at each pixel, rho the 2 x 1 black | white texture's bilinear,
// wrapping lookup: 0 at u = 1/4, 1 at 3/4, linear between and across the wrap (not the MTL's Kd 0.8,
// nor the vertices' radiosity). E is constant so that the supersampled product stays linear.
TEST(ImageContent, ATextureShowsAtEachPixel) {
  auto dir = test::scratch_dir("image-texture");
  const Rendered r = solved(
      dir, "textured", false, [](double, double) { return 7.0; }, [](double, double) { return 2.0; });
  const Image img = render_image(r.lr.scene, r.sol, linear_options(looking_down()));
  expect_pixels(
      img,
      [](double x, double, int) {
        const double u = (x + 1) / 4, d = u - 0.25 - std::floor(u - 0.25);
        const double rho = d < 0.5 ? 2 * d : 2 * (1 - d);
        return rho * 2.0 / M_PI;
      },
      "texture");
}

// Rays that leave the scene see the sky's radiance above the horizon of `up`, nothing below it,
// and nothing in an irradiance image.
TEST(ImageContent, RaysThatLeaveTheSceneSeeTheSkyAboveTheHorizon) {
  auto dir = test::scratch_dir("image-sky");
  const Rendered r = solved(dir, "grey", false, g_field, f_field);
  RenderOptions ro = linear_options(Camera{{0.f, 1.f, 0.f}, {0.f, 2.f, 0.f}, {0.f, 0.f, -1.f}, 40.f});
  ro.sky = {0.25f, 0.5f, 0.75f};
  const Image up = render_image(r.lr.scene, r.sol, ro);
  ASSERT_EQ(up.linear.size(), size_t(kSize) * kSize * 3);
  for (size_t i = 0; i < up.linear.size(); ++i) ASSERT_NEAR(up.linear[i], ro.sky[i % 3], 1e-6) << "pixel " << i / 3;
  ro.up = {0.f, -1.f, 0.f};
  for (const float x : render_image(r.lr.scene, r.sol, ro).linear) ASSERT_EQ(x, 0.f) << "below the horizon";
  ro.up = {0.f, 1.f, 0.f};
  ro.quantity = RenderOptions::Quantity::Irradiance;
  for (const float x : render_image(r.lr.scene, r.sol, ro).linear) ASSERT_EQ(x, 0.f) << "an irradiance image";
}
