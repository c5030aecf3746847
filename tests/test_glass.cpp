// Thin glass against exact answers: a square light over a black floor with a pane between them
// that covers every line from the light to the floor's discs. Photons pass straight through the
// pane with its transmitted fraction T (as new segments starting on the pane), so the floor sees
// T times Lambert's formula; the pane's own vertices count what arrives on their front (the
// light's full Lambert irradiance when the pane faces it, nothing when it faces away: the
// photons that passed start on the pane's plane and cross no disc of it). Tolerances from
// photon counts (accuracy_check.h): every photon carries the same power phi (the light is grey,
// and a photon that passes keeps its power, being passed with probability T), read from the
// solution and checked to be the same at every vertex.
#include <gtest/gtest.h>

#include <cmath>

#include "accuracy_check.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

struct PaneCase {
  const char* name;
  const char* mtl;  // the pane's material
  double T, rho;    // transmitted fraction and reflectance of the pane
  bool faces_light;
};

void PrintTo(const PaneCase& c, std::ostream* os) { *os << c.name; }

class Glass : public ::testing::TestWithParam<PaneCase> {};

}  // namespace

TEST_P(Glass, FloorSeesTheTransmittedFractionAndThePaneWhatArrivesOnItsFront) {
  const PaneCase& c = GetParam();
  auto dir = test::scratch_dir(std::string("glass-") + c.name);
  PaneUnderLight p;  // light 0.5 x 0.5 at height 1, pane 1.6 x 1.6 at 0.5, floor 2 x 2
  p.pane_mtl = c.mtl;
  p.pane_faces_light = c.faces_light;
  write_pane_under_light((dir / "pane.obj").string(), p);
  LoadResult lr = load_obj((dir / "pane.obj").string());
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.device = DeviceSpec::parse("cpu");
  o.photons = 1000000;
  o.radius = 0.05f;
  const Solution sol = solve(lr.scene, o);
  double phi = 0;
  for (size_t v = 0; v < sol.mesh.size(); ++v)
    if (sol.hits[v] > 0) {
      const double f = sol.irradiance[v][0] * sol.disc_area[v] / double(sol.hits[v]);
      if (phi == 0) phi = f;
      ASSERT_NEAR(f, phi, 1e-5 * phi) << "every photon carries the same power";
    }
  const double a = p.light_size / 2, h = p.light_height;
  const std::vector<P3> light{{-a, h, -a}, {-a, h, a}, {a, h, a}, {a, h, -a}};
  test::PoissonCheck floor, pane;
  for (size_t v = 0; v < sol.mesh.size(); ++v) {
    const float3 q = sol.mesh.pos[v];
    const P3 x{q.x + lr.scene.offset[0], q.y + lr.scene.offset[1], q.z + lr.scene.offset[2]};
    const double lambert = disc_average_lambert(light, x, o.radius, p.radiance);
    if (std::fabs(x[1]) < 1e-6) {
      floor.add(double(sol.hits[v]), c.T * lambert * sol.disc_area[v] / phi);
      EXPECT_EQ(sol.radiosity[v][0], 0.0) << "black floor";
    } else if (std::fabs(x[1] - p.pane_height) < 1e-6) {
      pane.add(double(sol.hits[v]), (c.faces_light ? lambert : 0.0) * sol.disc_area[v] / phi);
      EXPECT_NEAR(sol.radiosity[v][0], c.rho * sol.irradiance[v][0], 1e-6 * (1 + sol.irradiance[v][0]));
    }
  }
  floor.finish(250);
  pane.finish(60);
}

INSTANTIATE_TEST_SUITE_P(
    Panes, Glass,
    ::testing::Values(PaneCase{"sibenik_staklo", "Kd 0 0 0\nTf 0.5 0.5 0.5\nillum 6", 0.5, 0.0, true},
                      PaneCase{"facing_away", "Kd 0 0 0\nTf 0.5 0.5 0.5\nillum 6", 0.5, 0.0, false},
                      // d = 0.5 passes half; the covered half reflects by Kd: rho = 0.5 x 0.6.
                      PaneCase{"dissolve", "Kd 0.6 0.6 0.6\nd 0.5", 0.5, 0.3, true},
                      // Both: 1 - d = 0.2 passes, and Tf 0.25 of the rest: T = 0.2 + 0.8 x 0.25 = 0.4.
                      PaneCase{"dissolve_and_filter", "Kd 0 0 0\nd 0.8\nTf 0.25 0.25 0.25\nillum 4", 0.4, 0.0, true}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Glass, TfWithoutATransparentIllumModelIsOpaque) {
  auto dir = test::scratch_dir("glass-illum2");
  test::write_file(dir / "m.mtl",
                   "newmtl a\nKd 0.5 0.5 0.5\nTf 0.5 0.5 0.5\nillum 2\n"
                   "newmtl b\nKd 0.5 0.5 0.5\nTf 0.5 0.4 0.3\nillum 9\n");
  LoadResult lr = load_obj(test::write_file(dir / "t.obj",
                                            "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n"
                                            "usemtl b\nf 1 3 2\n"));
  ASSERT_EQ(lr.scene.materials.size(), 2u);
  EXPECT_FALSE(lr.scene.materials[0].transmits());
  EXPECT_FLOAT_EQ(lr.scene.materials[1].transmit[2], 0.3f);
  EXPECT_FLOAT_EQ(lr.scene.materials[1].reflectance()[1], 0.6f * 0.5f);
  test::write_file(dir / "bad.mtl", "newmtl c\nKd 0.5 0.5 0.5\nTf 1.5 0.5 0.5\nillum 4\n");
  try {
    load_obj(test::write_file(dir / "bad.obj", "mtllib bad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl c\nf 1 2 3\n"));
    FAIL() << "Tf 1.5 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.mtl:1: material 'c': Tf must lie in [0, 1]"), std::string::npos)
        << e.what();
  }
}
