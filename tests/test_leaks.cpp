// The leak suite: scenes where objects meet (a box against a wall, a thin wall between a lit and
// an unlit room, a table on legs, chair feet lying on a floor, a wall through a floor, a rug
// coplanar with the floor, a lamp just under a ceiling), every surface black under one square
// light, so that the reference path tracer (tests/test_reference.cpp) is exact for them. Each
// scene names its hidden surfaces (enclosed or behind a wall: exactly 0) and its contact lines.
// At defaults, hidden vertex sides read at most 1% of the lit mean, and random points within a
// band of the contact lines, interpolated from the result mesh, read the reference within 5% of
// the lit mean in L1; with grey surfaces (Kd 0.6), at defaults and with every bounce from the
// discs (--direct photons) at a fixed radius, the hidden sides still read at most 1%.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

#include "common/vec.h"
#include "reference/path_tracer.h"
#include "reference/surface_points.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// An axis-aligned box [lo, hi] of outward-facing quads (grid cells about `cell` wide), leaving out
// the faces whose bit is set in `open` (1 -x, 2 +x, 4 -y, 8 +y, 16 -z, 32 +z).
void box(ObjBuilder& b, P3 lo, P3 hi, double cell, unsigned open = 0) {
  const P3 c{(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2};
  auto n = [&](double len) { return std::max(1, int(std::lround(len / cell))); };
  const double x0 = lo[0], x1 = hi[0], y0 = lo[1], y1 = hi[1], z0 = lo[2], z1 = hi[2];
  const int nx = n(x1 - x0), ny = n(y1 - y0), nz = n(z1 - z0);
  if (!(open & 1)) b.quad_facing({x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {x0, y1, z0}, nz, ny, c, true);
  if (!(open & 2)) b.quad_facing({x1, y0, z0}, {x1, y0, z1}, {x1, y1, z1}, {x1, y1, z0}, nz, ny, c, true);
  if (!(open & 4)) b.quad_facing({x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}, nx, nz, c, true);
  if (!(open & 8)) b.quad_facing({x0, y1, z0}, {x1, y1, z0}, {x1, y1, z1}, {x0, y1, z1}, nx, nz, c, true);
  if (!(open & 16)) b.quad_facing({x0, y0, z0}, {x1, y0, z0}, {x1, y1, z0}, {x0, y1, z0}, nx, ny, c, true);
  if (!(open & 32)) b.quad_facing({x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}, nx, ny, c, true);
}

// A floor [-1, 1]^2 at y = 0 facing up, and a downward square light of side 2h centred at (x, y, z).
void floor_and_light(ObjBuilder& b, double kd, double cell, P3 light, double h = 0.25) {
  b.material("surface", {kd, kd, kd});
  b.material("light", {0, 0, 0}, {1, 1, 1});
  b.group("floor", "surface");
  const int n = int(std::lround(2 / cell));
  b.quad_facing({-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}, n, n, {0, 1, 0});
  b.group("light", "light");
  const double x = light[0], y = light[1], z = light[2];
  b.quad_facing({x - h, y, z - h}, {x + h, y, z - h}, {x + h, y, z + h}, {x - h, y, z + h}, 1, 1, {x, 0, z});
}

bool on_floor_top(const P3& p, const P3& n) { return std::fabs(p[1]) < 1e-6 && n[1] > 0.99; }
bool under_floor(const P3& p, const P3& n) { return std::fabs(p[1]) < 1e-6 && n[1] < -0.99; }
// Distance in the floor plane from (x, z) to the outline of the rectangle [x0, x1] x [z0, z1].
double to_outline(double x, double z, double x0, double x1, double z0, double z1) {
  const double dx = std::max({x0 - x, 0.0, x - x1}), dz = std::max({z0 - z, 0.0, z - z1});
  if (dx > 0 || dz > 0) return std::hypot(dx, dz);
  return std::min({x - x0, x1 - x, z - z0, z1 - z});
}
bool strictly_inside(double x, double z, double x0, double x1, double z0, double z1, double m = 1e-3) {
  return x > x0 + m && x < x1 - m && z > z0 + m && z < z1 - m;
}

struct Case {
  const char* name;
  void (*build)(ObjBuilder&, double kd);        // every surface but the lamp of reflectance kd
  bool (*hidden)(const P3& p, const P3& n);     // the reference reads 0 there by construction
  double (*contact)(const P3& p, const P3& n);  // distance to the nearest contact line
  double band;                                  // points this near a contact line are compared
};

// A box pushed against a wall (open at its back and bottom): the wall behind it and the floor
// under it are inside it.
const Case kBoxAgainstWall{"box against a wall",
                           [](ObjBuilder& b, double kd) {
                             floor_and_light(b, kd, 0.1, {0, 1, -0.2});
                             b.group("wall", "surface");
                             b.quad_facing({-1, 0, -1}, {1, 0, -1}, {1, 1, -1}, {-1, 1, -1}, 20, 10, {0, 0.5, 0});
                             b.group("box", "surface");
                             box(b, {-0.33, 0, -1}, {0.27, 0.37, -0.55}, 0.1, 4 | 16);
                           },
                           [](const P3& p, const P3& n) {
                             if (under_floor(p, n)) return true;
                             if (on_floor_top(p, n)) return strictly_inside(p[0], p[2], -0.33, 0.27, -1.1, -0.55);
                             if (std::fabs(p[2] + 1) < 1e-6 && n[2] > 0.99)
                               return p[0] > -0.33 + 1e-3 && p[0] < 0.27 - 1e-3 && p[1] < 0.37 - 1e-3;
                             return false;
                           },
                           [](const P3& p, const P3& n) {
                             if (on_floor_top(p, n))
                               return std::min(to_outline(p[0], p[2], -0.33, 0.27, -1.5, -0.55), std::fabs(p[2] + 1));
                             if (std::fabs(p[2] + 1) < 1e-6 && n[2] > 0.99)
                               return to_outline(p[0], p[1], -0.33, 0.27, -0.5, 0.37);
                             return kInf;
                           },
                           0.15};

// A closed room [-1, 1] x [0, 1] x [-1, 1] split by a wall 2 cm thick at x = 0.1 that meets the
// floor, the ceiling and both side walls; the lamp is on the left.
const Case kThinWall{
    "thin wall between a lit and an unlit room",
    [](ObjBuilder& b, double kd) {
      b.material("surface", {kd, kd, kd});
      b.material("light", {0, 0, 0}, {1, 1, 1});
      b.group("room", "surface");
      const P3 in{0, 0.5, 0};
      b.quad_facing({-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}, 19, 19, in);
      b.quad_facing({-1, 1, -1}, {1, 1, -1}, {1, 1, 1}, {-1, 1, 1}, 19, 19, in);
      b.quad_facing({-1, 0, -1}, {1, 0, -1}, {1, 1, -1}, {-1, 1, -1}, 19, 9, in);
      b.quad_facing({-1, 0, 1}, {1, 0, 1}, {1, 1, 1}, {-1, 1, 1}, 19, 9, in);
      b.quad_facing({-1, 0, -1}, {-1, 0, 1}, {-1, 1, 1}, {-1, 1, -1}, 19, 9, in);
      b.quad_facing({1, 0, -1}, {1, 0, 1}, {1, 1, 1}, {1, 1, -1}, 19, 9, in);
      b.group("partition", "surface");
      box(b, {0.09, 0, -1}, {0.11, 1, 1}, 0.1);
      b.group("light", "light");
      b.quad_facing({-0.7, 0.98, -0.3}, {-0.2, 0.98, -0.3}, {-0.2, 0.98, 0.3}, {-0.7, 0.98, 0.3}, 1, 1, in);
    },
    [](const P3& p, const P3& n) {
      (void)n;
      if (p[0] > 0.11 + 1e-3) return true;  // the unlit room
      return p[0] > 0.09 + 1e-3;            // the floor and ceiling under and over the partition, and its inside
    },
    [](const P3& p, const P3& n) {
      (void)n;
      return std::fabs(p[0] - 0.1) - 0.01;
    },
    0.15};

// A table top (a closed slab) on four square legs open at their feet.
constexpr double kLeg[4][2] = {{-0.45, -0.25}, {0.41, -0.25}, {-0.45, 0.21}, {0.41, 0.21}};
constexpr double kLegW = 0.04;
const Case kTable{"table on legs",
                  [](ObjBuilder& b, double kd) {
                    floor_and_light(b, kd, 0.1, {0.3, 1.2, 0.2}, 0.3);
                    b.group("top", "surface");
                    box(b, {-0.47, 0.45, -0.27}, {0.47, 0.5, 0.27}, 0.1);
                    b.group("legs", "surface");
                    for (const auto& l : kLeg) box(b, {l[0], 0, l[1]}, {l[0] + kLegW, 0.45, l[1] + kLegW}, 0.1, 4 | 8);
                  },
                  [](const P3& p, const P3& n) {
                    if (under_floor(p, n)) return true;
                    if (!on_floor_top(p, n)) return false;
                    for (const auto& l : kLeg)
                      if (strictly_inside(p[0], p[2], l[0], l[0] + kLegW, l[1], l[1] + kLegW)) return true;
                    return false;
                  },
                  [](const P3& p, const P3& n) {
                    if (!on_floor_top(p, n)) return kInf;
                    double d = kInf;
                    for (const auto& l : kLeg)
                      d = std::min(d, to_outline(p[0], p[2], l[0], l[0] + kLegW, l[1], l[1] + kLegW));
                    return d;
                  },
                  0.06};

// Chair feet: closed caps 3 x 1 x 3 cm whose bottoms lie face-down on the floor.
constexpr double kFoot[4][2] = {{-0.31, -0.27}, {0.23, -0.29}, {-0.33, 0.25}, {0.27, 0.19}};
constexpr double kFootW = 0.03;
const Case kChairFeet{"chair feet on a floor",
                      [](ObjBuilder& b, double kd) {
                        floor_and_light(b, kd, 0.1, {0, 0.8, 0});
                        b.group("feet", "surface");
                        for (const auto& f : kFoot) box(b, {f[0], 0, f[1]}, {f[0] + kFootW, 0.01, f[1] + kFootW}, 0.01);
                      },
                      [](const P3& p, const P3& n) {
                        if (under_floor(p, n)) return true;
                        if (!on_floor_top(p, n)) return false;
                        for (const auto& f : kFoot)
                          if (strictly_inside(p[0], p[2], f[0], f[0] + kFootW, f[1], f[1] + kFootW)) return true;
                        return false;
                      },
                      [](const P3& p, const P3& n) {
                        if (!on_floor_top(p, n)) return kInf;
                        double d = kInf;
                        for (const auto& f : kFoot)
                          d = std::min(d, to_outline(p[0], p[2], f[0], f[0] + kFootW, f[1], f[1] + kFootW));
                        return d;
                      },
                      0.05};

// A single-sheet wall at x = 0.23 from y = -0.5 to 0.8 through the floor, ending 20 cm inside the
// floor's borders (an end on the border is open: a disc there reaches past both), the lamp on
// its left. Below the floor no light comes: a ray from there to anything lit crosses the floor.
const Case kWallThroughFloor{
    "wall through a floor",
    [](ObjBuilder& b, double kd) {
      floor_and_light(b, kd, 0.1, {-0.3, 0.9, 0});
      b.group("wall", "surface");
      b.quad_facing({0.23, -0.5, -0.8}, {0.23, -0.5, 0.8}, {0.23, 0.8, 0.8}, {0.23, 0.8, -0.8}, 16, 13, {-1, 0, 0});
    },
    [](const P3& p, const P3& n) {
      if (under_floor(p, n)) return true;
      return std::fabs(p[0] - 0.23) < 1e-6 && p[1] < -1e-3;  // the wall below the floor, both sides
    },
    [](const P3& p, const P3& n) {
      if (on_floor_top(p, n)) return std::hypot(p[0] - 0.23, std::max(0.0, std::fabs(p[2]) - 0.8));
      if (std::fabs(p[0] - 0.23) < 1e-6) return std::fabs(p[1]);
      return kInf;
    },
    0.15};

// A rug coplanar with the floor, overlapping it, with its own grid.
const Case kCoplanarRug{
    "rug coplanar with the floor",
    [](ObjBuilder& b, double kd) {
      floor_and_light(b, kd, 0.1, {0.1, 0.7, 0});
      b.group("rug", "surface");
      b.quad_facing({-0.37, 0, -0.29}, {0.43, 0, -0.29}, {0.43, 0, 0.33}, {-0.37, 0, 0.33}, 11, 7, {0, 1, 0});
    },
    [](const P3& p, const P3& n) { return under_floor(p, n); },
    [](const P3& p, const P3& n) {
      if (!on_floor_top(p, n)) return kInf;
      return to_outline(p[0], p[2], -0.37, 0.43, -0.29, 0.33);
    },
    0.15};

// A lamp 5 mm under a ceiling (a black slab over the floor): the ceiling's top sees nothing, and
// its underside over the lamp, 10 cm in from the lamp's edge, sees out of the 5 mm gap only
// within 3 degrees of its plane (under 0.3% of a view), and so does the lamp's back.
const Case kLampUnderCeiling{"lamp just under a ceiling",
                             [](ObjBuilder& b, double kd) {
                               floor_and_light(b, kd, 0.1, {0, 0.995, 0});
                               b.group("ceiling", "surface");
                               b.quad_facing({-1, 1, -1}, {1, 1, -1}, {1, 1, 1}, {-1, 1, 1}, 20, 20, {0, 0, 0});
                             },
                             [](const P3& p, const P3& n) {
                               if (under_floor(p, n)) return true;
                               if (std::fabs(p[1] - 1) < 1e-6)
                                 return n[1] > 0.99 || strictly_inside(p[0], p[2], -0.25, 0.25, -0.25, 0.25, 0.1);
                               return std::fabs(p[1] - 0.995) < 1e-6 && n[1] > 0.99 &&  // the lamp's back, as far in
                                      strictly_inside(p[0], p[2], -0.25, 0.25, -0.25, 0.25, 0.1);
                             },
                             [](const P3& p, const P3& n) {
                               if (std::fabs(p[1] - 1) < 1e-6 && n[1] < -0.99)
                                 return to_outline(p[0], p[2], -0.25, 0.25, -0.25, 0.25);
                               return kInf;
                             },
                             0.15};

P3 world(const Scene& s, const float3& p) { return {p.x + s.offset[0], p.y + s.offset[1], p.z + s.offset[2]}; }
P3 p3(const float3& n) { return {n.x, n.y, n.z}; }

struct Solved {
  LoadResult lr;
  Solution sol;
};

Solved solve_case(const std::string& obj, Direct direct) {
  Solved r{load_obj(obj), {}};
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.direct = direct;
  if (direct == Direct::Rays) {
    o.photons = 100000;
    o.refine = Refine::Auto;  // the CLI's defaults
  } else {
    o.photons = 400000;
    o.radius = 0.03;
  }
  if (const char* b = std::getenv("LEAK_BREAK")) {
    const std::string k = b;
    if (k == "contact") o.contact_split = false;
    if (k == "crease") o.crease_fix = false;
    if (k == "concave") o.concave_fix = false;
    if (k == "boundary") o.boundary_fix = false;
    if (k == "onesided") o.one_sided = true;
  }
  r.sol = solve(r.lr.scene, o);
  return r;
}

struct Measured {
  double lit_mean = 0, band_error = 0, hidden_max = 0;
  int band_points = 0, hidden_sides = 0, lit_sides = 0;
  std::string worst;
};

// With a reference (black scenes): the band's L1 error against it and its lit mean; without (grey
// scenes, whose hidden sides still read exactly 0): the lit mean of the result's own vertex sides.
Measured measure(const Case& c, const Solved& r, bool with_reference) {
  const Scene& s = r.lr.scene;
  const Solution& sol = r.sol;
  Measured m;
  for (uint32_t v = 0; v < sol.mesh.size(); ++v) {
    const P3 w = world(s, sol.mesh.pos[v]);
    for (int side = 0; side < 2; ++side) {
      const float3 n = side == 0 ? sol.mesh.nrm[v] : sol.mesh.nrm[v] * -1.f;
      const double e = side == 0 ? sol.irradiance[v][0] : sol.irradiance_back[v][0];
      if (!c.hidden(w, p3(n))) {
        if (!with_reference && e > 0) m.lit_mean += e, ++m.lit_sides;
        continue;
      }
      ++m.hidden_sides;
      if (e > m.hidden_max) {
        m.hidden_max = e;
        m.worst = "vertex " + std::to_string(v) + " at (" + std::to_string(w[0]) + ", " + std::to_string(w[1]) + ", " +
                  std::to_string(w[2]) + (side ? ") back" : ") front");
      }
    }
  }
  if (!with_reference) {
    m.lit_mean /= std::max(m.lit_sides, 1);
    return m;
  }
  // Random points: those in the band, and a few hundred others for the lit mean.
  std::vector<SurfaceSample> kept;
  std::vector<ReferencePoint> refs;
  for (const SurfaceSample& p : random_surface_points(s, 30000, 11)) {
    const P3 w = world(s, p.pos);
    for (const float sign : {1.f, -1.f}) {
      const float3 n = p.normal * sign;
      if (c.contact(w, p3(n)) < c.band || (kept.size() < 400 && !c.hidden(w, p3(n)))) {
        kept.push_back({p.pos, n, p.tri});
        refs.push_back({p.pos, n});
      }
    }
  }
  const ReferenceTracer rt(s, DistantLights{});
  const std::vector<ReferenceValue> ref = rt.irradiance(refs, 2000, 3);
  for (const ReferenceValue& v : ref)
    if (v.e[0] > 0) m.lit_mean += v.e[0], ++m.lit_sides;
  m.lit_mean /= std::max(m.lit_sides, 1);
  const MeshLocator loc(sol.mesh, s.offset);
  double err = 0;
  for (size_t i = 0; i < kept.size(); ++i) {
    if (c.contact(world(s, kept[i].pos), p3(kept[i].normal)) >= c.band) continue;
    const MeshLocator::Location l = loc.locate(kept[i].pos, s.offset, kept[i].normal);
    EXPECT_TRUE(l.found);
    err += std::fabs(interpolate_irradiance(sol, l, kept[i].normal) - ref[i].e[0]);
    ++m.band_points;
  }
  m.band_error = err / std::max(m.band_points, 1) / m.lit_mean;
  return m;
}

class Leaks : public ::testing::TestWithParam<const Case*> {};

std::string id(const Case& c) {
  std::string n = c.name;
  for (char& ch : n) ch = std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  return n;
}

std::string write_case(const Case& c, double kd, const std::string& name) {
  ObjBuilder b;
  c.build(b, kd);
  const std::string obj = (test::scratch_dir("leaks-" + id(c) + "-" + name) / "scene.obj").string();
  b.write(obj);
  return obj;
}

// Black: the direct light alone, which the reference gives exactly, at defaults. Grey (Kd 0.6),
// with every bounce from the discs at a fixed radius: the hidden sides still read 0.
TEST_P(Leaks, HiddenSidesReadZeroAndContactBandsReadTheReference) {
  const Case& c = *GetParam();
  const std::string black = write_case(c, 0.0, "black"), grey = write_case(c, 0.6, "grey");
  const Measured a = measure(c, solve_case(black, Direct::Rays), true);
  const Measured p = measure(c, solve_case(grey, Direct::Photons), false);
  std::printf(
      "%s: black at defaults: band error %.2f%% of the lit mean over %d points, hidden max %.3g of %d sides "
      "(%s); grey, --direct photons at r = 0.03: hidden max %.2f%% of the lit mean (%s)\n",
      c.name, 100 * a.band_error, a.band_points, a.hidden_max, a.hidden_sides, a.worst.c_str(),
      100 * p.hidden_max / p.lit_mean, p.worst.c_str());
  ASSERT_GT(a.lit_mean, 0.0);
  ASSERT_GT(p.lit_mean, 0.0);
  EXPECT_GT(a.hidden_sides, 0);
  EXPECT_GT(a.band_points, 200);
  EXPECT_LE(a.hidden_max, 0.01 * a.lit_mean) << c.name << ": " << a.worst;
  EXPECT_LE(a.band_error, 0.05) << c.name;
  EXPECT_LE(p.hidden_max, 0.01 * p.lit_mean) << c.name << " (grey, --direct photons): " << p.worst;
}

// Grey at defaults: the disc light of the refinement's vertices at contacts and of the vertices
// just inside a foot.
class LeaksGrey : public ::testing::TestWithParam<const Case*> {};

TEST_P(LeaksGrey, HiddenSidesReadZeroAtDefaultsUnderIndirectLight) {
  const Case& c = *GetParam();
  const Measured g = measure(c, solve_case(write_case(c, 0.6, "grey"), Direct::Rays), false);
  std::printf("%s: grey at defaults: hidden max %.2f%% of the lit mean (%s)\n", c.name, 100 * g.hidden_max / g.lit_mean,
              g.worst.c_str());
  ASSERT_GT(g.lit_mean, 0.0);
  EXPECT_LE(g.hidden_max, 0.01 * g.lit_mean) << c.name << " (grey): " << g.worst;
}

INSTANTIATE_TEST_SUITE_P(Scenes, Leaks,
                         ::testing::Values(&kBoxAgainstWall, &kThinWall, &kTable, &kChairFeet, &kWallThroughFloor,
                                           &kCoplanarRug, &kLampUnderCeiling),
                         [](const auto& info) { return id(*info.param); });
INSTANTIATE_TEST_SUITE_P(Scenes, LeaksGrey,
                         ::testing::Values(&kBoxAgainstWall, &kThinWall, &kTable, &kChairFeet, &kWallThroughFloor,
                                           &kCoplanarRug, &kLampUnderCeiling),
                         [](const auto& info) { return id(*info.param); });

}  // namespace
