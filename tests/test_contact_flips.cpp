// The Delaunay flips where the contact splits worked (scene/contact_flips.h): points inserted as
// fans into a floor leave slivers reaching across it; the flips leave every interior edge locally
// Delaunay, keep every vertex, the floor's area and its texture coordinates, and never make an
// edge that crosses a contact (a wall standing on the floor).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include <tpde/load.h>

#include "common/vec.h"
#include "scene/contact_flips.h"
#include "scene/contact_split.h"

using namespace tpde;

namespace {

// A 2 x 2 floor (two triangles, texture coordinates its x and z) and, with `wall`, a wall across
// it at x = 0.3 from z = -0.5 to 0.5, standing on it.
LoadResult floor_scene(bool wall) {
  ArrayScene a;
  a.positions = {-1, 0, -1, -1, 0, 1, 1, 0, 1, 1, 0, -1};
  a.triangles = {0, 1, 2, 0, 2, 3};
  a.materials.resize(1);
  a.mesh_names = {"floor"};
  a.mesh_of = {0, 0};
  if (wall) {
    for (double v : {0.3, 0.0, -0.5, 0.3, 0.0, 0.5, 0.3, 1.0, 0.5, 0.3, 1.0, -0.5}) a.positions.push_back(v);
    for (uint32_t v : {4u, 5u, 6u, 4u, 6u, 7u}) a.triangles.push_back(v);
    a.mesh_names.push_back("wall");
    a.mesh_of.push_back(1), a.mesh_of.push_back(1);
  }
  return make_scene("floor", a);
}

// Inserts point p (relative to the scene's offset) into the floor triangle holding it as a fan of
// three (as the contact corners do).
void insert_as_fan(SampleMesh& m, float3 p) {
  for (size_t t = 0; t < m.tris.size(); ++t) {
    const auto tri = m.tris[t];
    const float3 a = m.pos[tri[0]], b = m.pos[tri[1]], c = m.pos[tri[2]];
    if (m.mesh[tri[0]] != 0) continue;
    const float3 n = cross(b - a, c - a);
    const float w0 = dot(cross(c - b, p - b), n) / dot(n, n), w1 = dot(cross(a - c, p - c), n) / dot(n, n);
    const float w2 = 1.f - w0 - w1;
    if (w0 <= 1e-4f || w1 <= 1e-4f || w2 <= 1e-4f) continue;
    const uint32_t v = uint32_t(m.size());
    m.pos.push_back(p), m.nrm.push_back(m.nrm[tri[0]]), m.mesh.push_back(m.mesh[tri[0]]);
    m.material.push_back(m.material[tri[0]]);
    const auto uv = m.uv[t];
    const float2 q{uv[0].x * w0 + uv[1].x * w1 + uv[2].x * w2, uv[0].y * w0 + uv[1].y * w1 + uv[2].y * w2};
    m.tris[t] = {tri[0], tri[1], v}, m.uv[t] = {uv[0], uv[1], q};
    m.tris.push_back({tri[1], tri[2], v}), m.uv.push_back({uv[1], uv[2], q});
    m.tris.push_back({tri[2], tri[0], v}), m.uv.push_back({uv[2], uv[0], q});
    return;
  }
}

double angle_at(const float3& o, const float3& p, const float3& q) {
  const float3 u = p - o, v = q - o;
  return std::atan2(double(length(cross(u, v))), double(dot(u, v)));
}

// The largest sum of the two angles opposite an interior floor edge (pi or less: Delaunay).
double worst_opposite_angles(const SampleMesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, std::vector<uint32_t>> opposite;
  for (const auto& t : m.tris)
    for (int k = 0; k < 3; ++k)
      opposite[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}].push_back(t[(k + 2) % 3]);
  double worst = 0;
  for (const auto& [e, o] : opposite)
    if (o.size() == 2 && m.mesh[e.first] == 0)
      worst = std::max(worst, angle_at(m.pos[o[0]], m.pos[e.first], m.pos[e.second]) +
                                  angle_at(m.pos[o[1]], m.pos[e.first], m.pos[e.second]));
  return worst;
}

double floor_area(const SampleMesh& m) {
  double a = 0;
  for (const auto& t : m.tris)
    if (m.mesh[t[0]] == 0) a += 0.5 * double(length(cross(m.pos[t[1]] - m.pos[t[0]], m.pos[t[2]] - m.pos[t[0]])));
  return a;
}

// The texture coordinates the floor's corners get: world (x, z) mapped onto [0, 1]^2.
float2 floor_uv(const Scene& s, const float3& p) {
  return float2{float(0.5 * (double(p.x) + s.offset[0] + 1.0)), float(0.5 * (double(p.z) + s.offset[2] + 1.0))};
}

// A ring of points near the floor's centre, each inserted as a fan: slivers to the far corners.
SampleMesh fanned_floor(const Scene& s, size_t* first) {
  SampleMesh m = build_sample_mesh(s);
  for (size_t t = 0; t < m.tris.size(); ++t)
    for (int k = 0; k < 3; ++k) m.uv[t][size_t(k)] = floor_uv(s, m.pos[m.tris[t][size_t(k)]]);
  *first = m.size();
  for (int i = 0; i < 12; ++i) {
    const float a = float(i) * 2.f * float(M_PI) / 12.f;
    insert_as_fan(m, float3{float(0.1 + 0.2 * std::cos(a) - s.offset[0]), float(-s.offset[1]),
                            float(0.05 + 0.2 * std::sin(a) - s.offset[2])});
  }
  return m;
}

}  // namespace

TEST(ContactFlips, FansBecomeDelaunayWithTheSameVerticesAreaAndTextureCoordinates) {
  const LoadResult lr = floor_scene(false);
  size_t first = 0;
  SampleMesh m = fanned_floor(lr.scene, &first);
  const SampleMesh before = m;
  ASSERT_GT(worst_opposite_angles(before), M_PI + 0.5);  // the fans' slivers
  const ContactFinder f(lr.scene, 30.f);
  EXPECT_GT(flip_contact_triangles(m, first, f), 0u);
  EXPECT_LE(worst_opposite_angles(m), M_PI + 1e-3);
  ASSERT_EQ(m.pos.size(), before.pos.size());
  for (size_t v = 0; v < m.size(); ++v)
    EXPECT_TRUE(m.pos[v].x == before.pos[v].x && m.pos[v].y == before.pos[v].y && m.pos[v].z == before.pos[v].z) << v;
  EXPECT_EQ(m.tris.size(), before.tris.size());
  EXPECT_NEAR(floor_area(m), floor_area(before), 1e-5);
  // Every corner's texture coordinates are still its own (x, z), as they were before.
  for (size_t t = 0; t < m.tris.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const float2 want = floor_uv(lr.scene, m.pos[m.tris[t][size_t(k)]]);
      EXPECT_NEAR(m.uv[t][size_t(k)].x, want.x, 1e-5f) << t;
      EXPECT_NEAR(m.uv[t][size_t(k)].y, want.y, 1e-5f) << t;
    }
}

TEST(ContactFlips, NoFlipMakesAnEdgeAcrossAWallOnTheFloor) {
  const LoadResult lr = floor_scene(true);
  size_t first = 0;
  SampleMesh m = fanned_floor(lr.scene, &first);
  const ContactFinder f(lr.scene, 30.f);
  auto crossing_edges = [&] {
    std::set<std::pair<uint32_t, uint32_t>> out;
    for (const auto& t : m.tris)
      for (int k = 0; k < 3; ++k)
        if (f.crosses(m, t[k], t[(k + 1) % 3]))
          out.insert({std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])});
    return out;
  };
  const auto before = crossing_edges();
  ASSERT_FALSE(before.empty());  // the fans' own edges cross the wall: only a split removes them
  EXPECT_GT(flip_contact_triangles(m, first, f), 0u);
  for (const auto& e : crossing_edges())
    EXPECT_TRUE(before.count(e)) << "a flip made edge " << e.first << "-" << e.second;
}
