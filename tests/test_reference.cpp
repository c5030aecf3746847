// The reference path tracer (reference/path_tracer.h) against closed forms: the furnace (every
// bounce), Lambert's formula under a polygon light (the light samples, with MIS), the low
// occluder's penumbra and umbra (visibility), the sky and the sun over an open floor, and a thin
// glass pane. Each value must be within 0.5% of the exact answer (the bar for a
// reference) and within 4.5 of its own standard errors: the error bar comes from the spread of
// independent paths, so a bias larger than the noise fails the second test even where the first
// is loose.
#include <gtest/gtest.h>

#include <cmath>

#include "common/vec.h"
#include "reference/path_tracer.h"
#include "reference/surface_points.h"
#include "scene/texture.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

float3 local(const Scene& s, P3 p) {
  return float3{float(p[0] - s.offset[0]), float(p[1] - s.offset[1]), float(p[2] - s.offset[2])};
}

// Checks E at each point against the exact values, channel 0 (grey scenes).
void expect_exact(const ReferenceTracer& rt, const Scene& s, const std::vector<P3>& at, const std::vector<P3>& normals,
                  const std::vector<double>& exact, uint64_t paths, double floor_abs = 0) {
  std::vector<ReferencePoint> pts;
  for (size_t i = 0; i < at.size(); ++i)
    pts.push_back({local(s, at[i]), float3{float(normals[i][0]), float(normals[i][1]), float(normals[i][2])}});
  const std::vector<ReferenceValue> v = rt.irradiance(pts, paths, 7);
  for (size_t i = 0; i < at.size(); ++i) {
    const double e = v[i].e[0], se = v[i].se[0], x = exact[i];
    EXPECT_LE(std::fabs(e - x), 0.005 * x + floor_abs)
        << "at (" << at[i][0] << ", " << at[i][1] << ", " << at[i][2] << "): " << e << " against " << x;
    // The test's power: the noise is well under the 0.5% allowed.
    EXPECT_LE(se, 0.0015 * x + floor_abs) << "too few paths for the tolerance";
    EXPECT_LE(std::fabs(e - x), 4.5 * se + floor_abs)
        << "at (" << at[i][0] << ", " << at[i][1] << ", " << at[i][2] << "): " << e << " +- " << se << " against " << x;
  }
}

}  // namespace

TEST(Reference, FurnaceIsPiLeOverOneMinusRho) {
  const auto dir = test::scratch_dir("ref-furnace");
  FurnaceBox p;
  p.reflectance = 0.5;
  p.res = 2;
  write_furnace_box((dir / "f.obj").string(), p);
  const Scene s = load_obj((dir / "f.obj").string()).scene;
  const ReferenceTracer rt(s, DistantLights{});
  // Inside a closed box of side 2 centred at the origin: a face centre, an edge, a corner region.
  const std::vector<P3> at = {{0, -1, 0}, {0.99, -1, 0.99}, {-0.999, 0.3, -0.999}, {0.5, 1, -0.2}};
  const std::vector<P3> n = {{0, 1, 0}, {0, 1, 0}, {1, 0, 0}, {0, -1, 0}};
  expect_exact(rt, s, at, n, std::vector<double>(at.size(), M_PI / (1 - 0.5)), 100000);
}

TEST(Reference, TexturedFurnaceUsesTheTexture) {
  // A uniform grey texture of reflectance 0.5 (sRGB code 188) over a Kd of 1: E = pi Le / (1 - 0.5).
  const auto dir = test::scratch_dir("ref-tex");
  const int w = 4, h = 4;
  std::string ppm = "P6\n4 4\n255\n";
  // A PNG through stb would need the writer; the loader reads any stb_image format, PPM included.
  for (int i = 0; i < w * h * 3; ++i) ppm += char(188);
  test::write_file(dir / "grey.ppm", ppm);
  FurnaceBox p;
  p.reflectance = 1.0;
  p.res = 2;
  p.mtl_extra = "map_Kd grey.ppm";
  p.uv_repeats = 1;
  write_furnace_box((dir / "f.obj").string(), p);
  const Scene s = load_obj((dir / "f.obj").string()).scene;
  const double rho = srgb_to_linear(188);
  const ReferenceTracer rt(s, DistantLights{});
  const std::vector<P3> at = {{0, -1, 0}, {0.3, 0.2, 1}};
  const std::vector<P3> n = {{0, 1, 0}, {0, 0, -1}};
  expect_exact(rt, s, at, n, std::vector<double>(at.size(), M_PI / (1 - rho)), 300000);
}

TEST(Reference, LambertUnderASquareLight) {
  const auto dir = test::scratch_dir("ref-lambert");
  LightOverFloor p;
  p.height = 0.5;
  p.light_size = 0.5;
  write_light_over_floor((dir / "l.obj").string(), p);
  const Scene s = load_obj((dir / "l.obj").string()).scene;
  const ReferenceTracer rt(s, DistantLights{});
  const double a = p.light_size / 2, h = p.height;
  const std::vector<P3> light = {{-a, h, -a}, {a, h, -a}, {a, h, a}, {-a, h, a}};
  std::vector<P3> at = {{0, 0, 0}, {0.2, 0, 0.1}, {0.6, 0, -0.3}, {0.95, 0, 0.95}, {0.26, 0, 0}},
                  n(at.size(), P3{0, 1, 0});
  // A point just under the light's edge, nearly in its plane: solid-angle-heavy, MIS at work.
  at.push_back({0.1, 0.49, 0.1});
  n.push_back({0, 1, 0});
  std::vector<double> exact;
  for (size_t i = 0; i < at.size(); ++i) exact.push_back(lambert_irradiance(light, at[i], n[i], p.radiance));
  expect_exact(rt, s, at, n, exact, 200000);
}

TEST(Reference, LowOccluderPenumbraAndUmbra) {
  const auto dir = test::scratch_dir("ref-occluder");
  LowOccluder p;
  p.res = 4;
  write_low_occluder((dir / "o.obj").string(), p);
  const Scene s = load_obj((dir / "o.obj").string()).scene;
  const ReferenceTracer rt(s, DistantLights{});
  std::vector<P3> at = {{0, 0, 0}, {0.29, 0, 0}, {0.31, 0, 0.1}, {0.35, 0, 0.35}, {0.8, 0, 0}};
  std::vector<double> exact;
  for (const P3& x : at) exact.push_back(low_occluder_irradiance(p, x[0], x[2]));
  // The umbra is exactly 0: an absolute floor of 1e-9 lets only that through.
  expect_exact(rt, s, at, std::vector<P3>(at.size(), P3{0, 1, 0}), exact, 100000, 1e-9);
}

TEST(Reference, SkyAndSunOverAnOpenFloor) {
  const auto dir = test::scratch_dir("ref-sky");
  SquareOverFloor p;
  write_square_over_floor((dir / "s.obj").string(), p);
  const Scene s = load_obj((dir / "s.obj").string()).scene;
  const double a = p.square / 2, h = p.height;
  const std::vector<P3> square = {{-a, h, -a}, {a, h, -a}, {a, h, a}, {-a, h, a}};
  const std::vector<P3> at = {{0, 0, 0}, {0.3, 0, 0.1}, {0.8, 0, -0.8}};
  const std::vector<P3> up(at.size(), P3{0, 1, 0});
  {
    DistantLights sky;
    sky.sky = {2.f, 2.f, 2.f};
    const ReferenceTracer rt(s, sky);
    std::vector<double> exact;
    for (const P3& x : at) exact.push_back(M_PI * 2.0 - lambert_irradiance(square, x, {0, 1, 0}, 2.0));
    expect_exact(rt, s, at, up, exact, 400000);
  }
  {
    // A sun 30 degrees from the zenith: E_sun cos 30 where it sees the sun, 0 in the umbra.
    DistantLights sun;
    sun.sun = true;
    sun.sun_dir = normalize(float3{0.5f, float(std::sqrt(3.0) / 2), 0.f});
    sun.sun_irradiance = {3.f, 3.f, 3.f};
    sun.sun_half_angle = 0.25f * float(M_PI) / 180.f;
    const ReferenceTracer rt(s, sun);
    // The square's umbra is the square shifted by -h tan 30 along x.
    const double shift = -h * std::tan(M_PI / 6);
    const std::vector<P3> pts = {{shift, 0, 0}, {0.8, 0, 0.5}, {-0.9, 0, -0.9}};
    const std::vector<double> exact = {0.0, 3.0 * std::sqrt(3.0) / 2, 3.0 * std::sqrt(3.0) / 2};
    expect_exact(rt, s, pts, up, exact, 4000, 1e-9);
  }
}

TEST(Reference, ThinGlassPassesItsTransmittance) {
  const auto dir = test::scratch_dir("ref-glass");
  PaneUnderLight p;
  write_pane_under_light((dir / "g.obj").string(), p);
  const Scene s = load_obj((dir / "g.obj").string()).scene;
  const ReferenceTracer rt(s, DistantLights{});
  const double a = p.light_size / 2, h = p.light_height;
  const std::vector<P3> light = {{-a, h, -a}, {a, h, -a}, {a, h, a}, {-a, h, a}};
  const std::vector<P3> at = {{0, 0, 0}, {0.3, 0, -0.2}};
  std::vector<double> exact;
  for (const P3& x : at) exact.push_back(0.5 * lambert_irradiance(light, x, {0, 1, 0}, p.radiance));
  expect_exact(rt, s, at, std::vector<P3>(at.size(), P3{0, 1, 0}), exact, 200000);
}

TEST(Reference, SurfacePointsAreLocatedOnAFinerMesh) {
  // A result mesh is the scene's triangles split: every random point on the scene lies in one of
  // them, and its weights rebuild it.
  const auto dir = test::scratch_dir("ref-locate");
  LightOverFloor p;
  p.res = 3;
  write_light_over_floor((dir / "l.obj").string(), p);
  const Scene s = load_obj((dir / "l.obj").string()).scene;
  SampleMesh m = build_sample_mesh(s);
  refine_max_edge(m, 0.1f);
  const MeshLocator loc(m, s.offset);
  const std::vector<SurfaceSample> pts = random_surface_points(s, 500, 3);
  ASSERT_EQ(pts.size(), 500u);
  for (const SurfaceSample& q : pts) {
    const MeshLocator::Location l = loc.locate(q.pos, s.offset, q.normal);
    ASSERT_TRUE(l.found);
    const auto& t = m.tris[l.tri];
    const float3 x = m.pos[t[0]] * l.weight[0] + m.pos[t[1]] * l.weight[1] + m.pos[t[2]] * l.weight[2];
    EXPECT_LT(std::fabs(x.x - q.pos.x) + std::fabs(x.y - q.pos.y) + std::fabs(x.z - q.pos.z), 1e-5f);
    EXPECT_LT(l.distance, 1e-5f);
  }
}
