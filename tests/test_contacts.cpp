// Contact lines (scene/contact_split.h): a box standing on a floor, turned against the floor's
// grid, under a square light, everything black so that the light is direct and the reference path
// tracer exact for it (tests/test_reference.cpp). At defaults the result mesh must follow the
// box's foot: no floor triangle away from its corners has corners strictly inside and strictly
// outside the footprint (without the contact split, hundreds do); the corners of the floor's
// triangles under the box read 0; and floor
// points within a quarter of the box's side of its foot, interpolated from the result mesh, read
// the reference within 5% of the lit mean in L1.
#include <gtest/gtest.h>

#include <cmath>

#include "common/vec.h"
#include "reference/path_tracer.h"
#include "reference/surface_points.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

constexpr double kTurn = 0.5;                 // radians: the box's edges cross the floor grid
constexpr double kHalf = 0.3, kHeight = 0.4;  // the box: 0.6 x 0.6 x 0.4, centred at the origin

// A floor corner (x, z) in the box's own frame.
std::array<double, 2> in_box(double x, double z) {
  return {std::cos(kTurn) * x + std::sin(kTurn) * z, -std::sin(kTurn) * x + std::cos(kTurn) * z};
}
double inside_by(double x, double z) {  // > 0 inside the footprint, by how much
  const auto q = in_box(x, z);
  return kHalf - std::max(std::fabs(q[0]), std::fabs(q[1]));
}

std::string box_on_floor(const std::filesystem::path& dir) {
  ObjBuilder b;
  b.material("black", {0, 0, 0});
  b.material("light", {0, 0, 0}, {1, 1, 1});
  b.group("floor", "black");
  b.quad_facing({-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}, 3, 3, {0, 1, 0});
  b.group("light", "light");
  b.quad_facing({-0.25, 1, 0.35}, {0.25, 1, 0.35}, {0.25, 1, 0.85}, {-0.25, 1, 0.85}, 1, 1, {0, 0, 0.6});
  b.group("box", "black");
  auto corner = [](double u, double v, double y) {
    return P3{std::cos(kTurn) * u - std::sin(kTurn) * v, y, std::sin(kTurn) * u + std::cos(kTurn) * v};
  };
  P3 c[8];
  for (int k = 0; k < 8; ++k)
    c[k] = corner((k & 1) ? kHalf : -kHalf, (k & 2) ? kHalf : -kHalf, (k & 4) ? kHeight : 0.0);
  const P3 mid{0, kHeight / 2, 0};
  const int faces[5][4] = {{4, 5, 7, 6}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};  // open bottom
  for (const auto& f : faces) b.quad_facing(c[f[0]], c[f[1]], c[f[2]], c[f[3]], 2, 2, mid, true);
  const std::string path = (dir / "box.obj").string();
  b.write(path);
  return path;
}

struct Solved {
  LoadResult lr;
  Solution sol;
};

Solved solve_box(const std::string& obj, bool contact_split) {
  Solved r{load_obj(obj), {}};
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.photons = 100000;
  o.refine = Refine::Auto;
  o.contact_split = contact_split;
  r.sol = solve(r.lr.scene, o);
  return r;
}

// L1 error over floor points near the foot, against the reference, over the lit mean.
double near_foot_error(const Solved& r) {
  const Scene& s = r.lr.scene;
  const std::vector<SurfaceSample> pts = random_surface_points(s, 6000, 5);
  std::vector<ReferencePoint> near;
  std::vector<SurfaceSample> kept;
  for (const SurfaceSample& p : pts) {
    const double x = p.pos.x + s.offset[0], z = p.pos.z + s.offset[2];
    if (std::fabs(p.pos.y + s.offset[1]) > 1e-6 || std::fabs(inside_by(x, z)) > 0.25 * 2 * kHalf) continue;
    near.push_back({p.pos, float3{0, 1, 0}});
    kept.push_back(p);
  }
  const ReferenceTracer rt(s, DistantLights{});
  const std::vector<ReferenceValue> ref = rt.irradiance(near, 2000, 3);
  const MeshLocator loc(r.sol.mesh, s.offset);
  double err = 0, lit = 0;
  int n_lit = 0;
  for (size_t i = 0; i < kept.size(); ++i) {
    const MeshLocator::Location l = loc.locate(kept[i].pos, s.offset, float3{0, 1, 0});
    EXPECT_TRUE(l.found);
    double e = 0;
    for (int k = 0; k < 3; ++k) e += l.weight[size_t(k)] * r.sol.irradiance[r.sol.mesh.tris[l.tri][size_t(k)]][0];
    err += std::fabs(e - ref[i].e[0]);
    if (ref[i].e[0] > 0) lit += ref[i].e[0], ++n_lit;
  }
  return err / double(kept.size()) / (lit / std::max(n_lit, 1));
}

// Floor triangles with corners strictly on both sides of the foot (a hair of tolerance: the split
// points lie on it), those with a corner within 1 cm of a corner of the foot apart: there the
// refinement's midpoint of a chord between two contact vertices cuts up to a millimetre inside.
struct Spanning {
  int away = 0, at_corners = 0;
};
Spanning spanning(const Solved& r) {
  const Scene& s = r.lr.scene;
  const SampleMesh& m = r.sol.mesh;
  Spanning n;
  for (const auto& t : m.tris) {
    bool in = false, out = false, floor = true, near_corner = false;
    for (uint32_t v : t) {
      const double x = m.pos[v].x + s.offset[0], z = m.pos[v].z + s.offset[2];
      floor &= std::fabs(m.pos[v].y + s.offset[1]) < 1e-6;
      const double d = inside_by(x, z);
      in |= d > 1e-4, out |= d < -1e-4;
      const auto q = in_box(x, z);
      near_corner |= std::hypot(std::fabs(q[0]) - kHalf, std::fabs(q[1]) - kHalf) < 0.01;
    }
    if (floor && in && out) ++(near_corner ? n.at_corners : n.away);
  }
  return n;
}

}  // namespace

TEST(Contacts, ABoxOnAFloorIsFollowedByTheMeshAndHidesItsFootprint) {
  const auto dir = test::scratch_dir("contacts-box");
  const Solved r = solve_box(box_on_floor(dir), true), plain = solve_box(box_on_floor(dir), false);
  const Scene& s = r.lr.scene;
  const SampleMesh& m = r.sol.mesh;
  EXPECT_GT(r.sol.stats.contact_vertices, 0u);
  const Spanning with_split = spanning(r), without = spanning(plain);
  EXPECT_EQ(with_split.away, 0) << "floor triangles with corners on both sides of the box's foot";
  EXPECT_LE(with_split.at_corners, 8) << "two triangles a corner at most";
  EXPECT_GT(without.away, 0) << "the scene no longer tests the split";
  auto floor_vertex = [&](uint32_t v) { return std::fabs(m.pos[v].y + s.offset[1]) < 1e-6 && m.nrm[v].y > 0.99f; };
  auto inside = [&](uint32_t v) { return inside_by(m.pos[v].x + s.offset[0], m.pos[v].z + s.offset[2]); };
  // The floor under the box reads 0: every corner of a floor triangle inside the foot (its
  // vertices there, or the copies on the foot); the lit floor's mean for scale.
  double lit = 0;
  int n_lit = 0, hidden = 0;
  for (const auto& t : m.tris) {
    if (!floor_vertex(t[0]) || !floor_vertex(t[1]) || !floor_vertex(t[2])) continue;
    const float3 c = (m.pos[t[0]] + m.pos[t[1]] + m.pos[t[2]]) * (1.f / 3.f);
    if (inside_by(c.x + s.offset[0], c.z + s.offset[2]) <= 1e-3) continue;
    ++hidden;
    for (const uint32_t v : t) EXPECT_LE(r.sol.irradiance[v][0], 0.0) << "a corner of a floor triangle under the box";
  }
  for (uint32_t v = 0; v < m.size(); ++v)
    if (floor_vertex(v) && inside(v) < -0.1) lit += r.sol.irradiance[v][0], ++n_lit;
  EXPECT_GT(hidden, 3);
  ASSERT_GT(n_lit, 10);
  EXPECT_GT(lit / n_lit, 0.0);
  const double with = near_foot_error(r), without_err = near_foot_error(plain);
  std::printf(
      "near the foot: L1 error %.1f%% of the lit mean with the contact split, %.1f%% without; %d triangles "
      "span the foot without it, %d at its corners with it\n",
      100 * with, 100 * without_err, without.away + without.at_corners, with_split.at_corners);
  EXPECT_LT(with, 0.05);
}
