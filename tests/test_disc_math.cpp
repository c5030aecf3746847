// Unit tests of the shared ray-disc math (kernels/disc_math.h) against the double-precision oracle:
// the Plücker side test, the pre-test's conservativeness, the exact disc test and its edge cases, and the boundary
// correction's reachable area.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "common/vec.h"
#include "disc_math.h"
#include "estimate_vertex.h"
#include "test_util.h"
#include "testkit/oracle.h"

using namespace tpde;
using namespace tpde::dev;

namespace {

using test::random_unit;

Segment make_seg(float3 o, float3 d, float t1) {
  Segment s{};
  s.o[0] = o.x, s.o[1] = o.y, s.o[2] = o.z;
  s.d[0] = d.x, s.d[1] = d.y, s.d[2] = d.z;
  s.t1 = t1;
  s.w[0] = s.w[1] = s.w[2] = 1;
  return s;
}

// A one-slab patch of half-angle theta around D, with axes U and V: nu x nv cells of cell_u by
// cell_v, the grid's corner at (u_origin, v_origin) on the axes, its binning plane at depth z.
TpPatch one_slab_patch(float3 D, float3 U, float3 V, float theta, float u_origin, float v_origin, float cell_u,
                       float cell_v, int nu, int nv, float z) {
  TpPatch p;
  p.D = float4{D.x, D.y, D.z, std::tan(theta)};
  p.U = float4{U.x, U.y, U.z, u_origin};
  p.V = float4{V.x, V.y, V.z, v_origin};
  p.G = float4{1.f / cell_u, std::sin(theta), 1.f / cell_v, 0};
  p.Z = float4{z, -1e30f, 1e30f, 0};
  p.grid = int4{nu, nv, 0, 0};
  return p;
}

struct CellRange {
  int u0 = 0, u1 = 0, v0 = 0, v1 = 0;
};

// Whether the ray (o, d), which crosses the one-sided disc (c, n, r), bins inside the disc's cell
// range in patch p (its range in `range`, when given).
testing::AssertionResult bins_in_footprint(const TpPatch& p, float3 c, float3 n, float r, float3 o, float3 d,
                                           CellRange* range = nullptr) {
  CellRange q;
  if (!tp_patch_cells(&p, c, n, 0, r, &q.u0, &q.u1, &q.v0, &q.v1)) return testing::AssertionFailure() << "no cells";
  if (range) *range = q;
  float pu, pv;
  tp_patch_point(&p, o, d, &pu, &pv);
  const int k = tp_cell_index(&p, pu, pv), cu = k % p.grid.x, cv = k / p.grid.x;
  if (cu >= q.u0 && cu <= q.u1 && cv >= q.v0 && cv <= q.v1) return testing::AssertionSuccess();
  return testing::AssertionFailure() << "cell (" << cu << ", " << cv << ") range [" << q.u0 << ", " << q.u1 << "] x ["
                                     << q.v0 << ", " << q.v1 << "] point (" << pu << ", " << pv << ")";
}

}  // namespace

TEST(Plucker, SideSignTellsWhichWayALinePasses) {
  // Edge along +x through the origin; a line along +z passing at y = +1 and one at y = -1.
  TpLine edge = tp_line(float3{0, 0, 0}, float3{1, 0, 0});
  float a = tp_side(tp_line(float3{0, 1, -5}, float3{0, 0, 1}), edge);
  float b = tp_side(tp_line(float3{0, -1, -5}, float3{0, 0, 1}), edge);
  EXPECT_NE(a, 0.f);
  EXPECT_LT(a * b, 0.f);
  // Intersecting lines have side zero.
  EXPECT_FLOAT_EQ(tp_side(tp_line(float3{3, 0, -5}, float3{0, 0, 1}), edge), 0.f);
}

TEST(Plucker, TriangleContainsTheDiscAndRejectsFarLines) {
  const float3 n{0, 0, 1};
  TpDiscTriangle t = tp_disc_triangle(n, 1.f);
  // Through the centre, both orientations.
  EXPECT_TRUE(tp_plucker_pretest(&t, float3{0, 0, 5}, float3{0, 0, -1}));
  EXPECT_TRUE(tp_plucker_pretest(&t, float3{0, 0, -5}, float3{0, 0, 1}));
  // Well outside the circumscribing triangle (circumradius 2).
  EXPECT_FALSE(tp_plucker_pretest(&t, float3{3, 0, 5}, float3{0, 0, -1}));
  EXPECT_FALSE(tp_plucker_pretest(&t, float3{0, -2.5f, 5}, float3{0, 0, -1}));
}

TEST(Plucker, PretestNeverRejectsAnExactCrossing) {
  // Rays aimed at random points near the rim of random discs, from random directions: every
  // crossing the exact test accepts must pass the pre-test.
  std::mt19937 g(7);
  std::uniform_real_distribution<float> U(0.f, 1.f);
  int crossings = 0;
  for (int i = 0; i < 200000; ++i) {
    float3 n = random_unit(g), u, v;
    tp_basis(n, &u, &v);
    float r = std::pow(10.f, -2.f + 3.f * U(g));  // 0.01 .. 10
    float phi = 6.2831853f * U(g), rad = r * (0.98f + 0.0199f * U(g));
    float3 x = (u * std::cos(phi) + v * std::sin(phi)) * rad;
    float3 d = random_unit(g);
    if (dot(d, n) > 0) d = d * -1.f;
    float back = r * (0.5f + 20.f * U(g));
    float3 oc = x - d * back;
    TpDiscTriangle t = tp_disc_triangle(n, r);
    if (tp_disc_crossing(oc, d, 2 * back, n, r * r, 1e-3f * r)) {
      ++crossings;
      ASSERT_TRUE(tp_plucker_pretest(&t, oc, d)) << "i=" << i;
    }
  }
  EXPECT_GT(crossings, 100000);
}

TEST(DiscTest, AgreesWithTheDoubleOracleAwayFromTies) {
  std::mt19937 g(11);
  std::uniform_real_distribution<float> U(-1.f, 1.f);
  int disagreements = 0, hits = 0;
  const float r = 0.1f, eps = 1e-4f;
  for (int i = 0; i < 500000; ++i) {
    float3 c{U(g), U(g), U(g)}, n = random_unit(g), o{U(g), U(g), U(g)}, d = random_unit(g);
    // Aim half the rays at the disc neighbourhood so that hits are common.
    if (i % 2) d = normalize((c + float3{U(g), U(g), U(g)} * (2 * r)) - o);
    float t1 = 3.f * (U(g) + 1.f) * 0.5f;
    Segment s = make_seg(o, d, t1);
    oracle::Crossing ref = oracle::crossing(s, {c.x, c.y, c.z}, {n.x, n.y, n.z}, r, eps);
    int got = tp_disc_crossing(o - c, d, t1, n, r * r, eps);
    hits += ref.hit;
    if (got != int(ref.hit) && ref.margin > 1e-5) ++disagreements;
  }
  EXPECT_GT(hits, 5000);
  EXPECT_EQ(disagreements, 0);
}

TEST(DiscTest, EdgeCases) {
  const float3 n{0, 0, 1};
  const float r = 1.f, r2 = 1.f, eps = 1e-3f;
  // Straight down through the centre, ending on the plane: counts (the photon lands there).
  EXPECT_TRUE(tp_disc_crossing(float3{0, 0, 2}, float3{0, 0, -1}, 2.f, n, r2, eps));
  // Ending just short of the plane (beyond the tolerance): no.
  EXPECT_FALSE(tp_disc_crossing(float3{0, 0, 2}, float3{0, 0, -1}, 1.99f, n, r2, eps));
  // Starting on the plane (a photon leaving the back of a thin wall): no.
  EXPECT_FALSE(tp_disc_crossing(float3{0, 0, 0}, float3{0, 0, -1}, 5.f, n, r2, eps));
  // From behind, going up: no (front side only).
  EXPECT_FALSE(tp_disc_crossing(float3{0, 0, -2}, float3{0, 0, 1}, 5.f, n, r2, eps));
  // Parallel to the plane: no, and no division by zero.
  EXPECT_FALSE(tp_disc_crossing(float3{-2, 0, 0.5f}, float3{1, 0, 0}, 5.f, n, r2, eps));
  // Grazing: 1e-7 rad below the horizon, from 0.5 above, crossing far outside: no; no NaN.
  float3 gd = normalize(float3{1, 0, -1e-7f});
  EXPECT_FALSE(tp_disc_crossing(float3{0, 0, 0.5f}, gd, kNoHit, n, r2, eps));
  // Grazing but crossing inside: origin 1e-3 above at x = -0.5... dir slope 1e-3.
  float3 gd2 = normalize(float3{1, 0, -4e-3f});
  EXPECT_TRUE(tp_disc_crossing(float3{-0.5f, 0, 2e-3f}, gd2, kNoHit, n, r2, eps));
  // Exactly at the rim and just inside/outside.
  EXPECT_TRUE(tp_disc_crossing(float3{0.999f, 0, 1}, float3{0, 0, -1}, 2.f, n, r2, eps));
  EXPECT_FALSE(tp_disc_crossing(float3{1.001f, 0, 1}, float3{0, 0, -1}, 2.f, n, r2, eps));
  (void)r;
  // Escaping segments (t1 = kNoHit) count when they pass through.
  EXPECT_TRUE(tp_disc_crossing(float3{0.2f, 0.1f, 3}, normalize(float3{0.1f, 0, -1}), kNoHit, n, r2, eps));
}

TEST(Patches, FootprintCoversEveryCrossingRay) {
  // A patch of half-angle theta around D; rays with directions inside it crossing a disc must be
  // binned inside the disc's widened cell range, with square cells and with cells 4 times taller
  // than wide (choose_cell_aspect's largest).
  for (const int aspect : {1, 4}) {
    SCOPED_TRACE("cell aspect " + std::to_string(aspect));
    std::mt19937 g(5);
    std::uniform_real_distribution<float> U(-1.f, 1.f);
    float3 D = normalize(float3{0.3f, -0.2f, 1.f}), Uu, Vv;
    tp_basis(D, &Uu, &Vv);
    const float theta = 0.2f;
    // Binning plane off the origin.
    const TpPatch p =
        one_slab_patch(D, Uu, Vv, theta, -3.f, -3.f, 0.05f, 0.05f * float(aspect), 120, 120 / aspect, 0.4f);
    int checked = 0;
    for (int i = 0; i < 200000; ++i) {
      float3 c{U(g), U(g), U(g)}, n = random_unit(g);
      if (dot(n, D) > 0) n = n * -1.f;
      float r = 0.05f;
      float3 u, v;
      tp_basis(n, &u, &v);
      float a = 3.14159265f * U(g), rad = r * std::sqrt(std::fabs(U(g)));
      float3 x = c + (u * std::cos(a) + v * std::sin(a)) * rad;
      // A direction within theta of D (rejection sampling on the cone).
      float3 d = normalize(D + float3{U(g), U(g), U(g)} * std::tan(theta));
      if (std::acos(std::min(1.f, dot(d, D))) > theta * 0.999f || dot(d, n) >= 0) continue;
      float3 o = x - d * 2.f;
      CellRange q;
      ASSERT_TRUE(bins_in_footprint(p, c, n, r, o, d, &q)) << "i=" << i;
      // The range is the footprint's, not the grid's: a taller cell covers fewer rows.
      float ru, rv;
      tp_footprint_radii(D, Uu, Vv, p.D.w, std::fabs(dot(c, D) - p.Z.x), n, r, &ru, &rv);
      ASSERT_LE(q.u1 - q.u0, int(std::ceil(2.f * ru * p.G.x)) + 1);
      ASSERT_LE(q.v1 - q.v0, int(std::ceil(2.f * rv * p.G.z)) + 1);
      ++checked;
    }
    EXPECT_GT(checked, 10000);
  }
}

TEST(Patches, FootprintOfADiscSeenEdgeOnIsASlit) {
  // tp_footprint_radii narrows a disc's footprint along an axis it is seen edge-on from: on cells
  // 40 times finer than the disc, every ray crossing it (aimed within 1e-3 r of the rim, from up to
  // 3 units away, directions anywhere in the cone) must still bin inside the range, for normals
  // within a few degrees of each patch axis; and a disc whose normal is U covers about half as
  // many columns as rows. (Where the bound is tightest: the next test.)
  std::mt19937 g(31);
  std::uniform_real_distribution<float> U(-1.f, 1.f), U01(0.f, 1.f);
  float3 D = normalize(float3{0.3f, -0.2f, 1.f}), Uu, Vv;
  tp_basis(D, &Uu, &Vv);
  const float theta = 0.15f, r = 0.2f, cell = r / 40.f;
  const int cells = 2000;
  const float corner = -0.5f * float(cells) * cell;
  const TpPatch p = one_slab_patch(D, Uu, Vv, theta, corner, corner, cell, cell, cells, cells, 0.1f);
  int checked = 0;
  for (const float3 axis : {Uu, Vv, D * -1.f})
    for (int i = 0; i < 100000; ++i) {
      const float3 c = float3{U(g), U(g), U(g)} * 1.5f;
      float3 n = normalize(axis + float3{U(g), U(g), U(g)} * 0.05f);
      if (dot(n, D) > 0) n = n * -1.f;
      float3 u, v;
      tp_basis(n, &u, &v);
      const float a = 3.14159265f * U(g), rad = r * (1.f - 1e-3f * U01(g));
      const float3 x = c + (u * std::cos(a) + v * std::sin(a)) * rad;
      const float3 d = normalize(D + float3{U(g), U(g), U(g)} * std::tan(theta));
      if (std::acos(std::min(1.f, dot(d, D))) > theta * 0.999f || dot(d, n) >= 0) continue;
      const float3 o = x - d * (3.f * U01(g) + 1e-2f);
      ASSERT_TRUE(bins_in_footprint(p, c, n, r, o, d))
          << "i=" << i << " n=(" << n.x << ", " << n.y << ", " << n.z << ")";
      ++checked;
    }
  EXPECT_GT(checked, 100000);
  // Edge-on along U, on the binning plane: r/2 (the bound of a zero sine) plus the spread of the
  // disc's depth, against the full r along V.
  const float3 c = D * p.Z.x;
  int u0, u1, v0, v1;
  ASSERT_TRUE(tp_patch_cells(&p, c, Uu, 1, r, &u0, &u1, &v0, &v1));
  EXPECT_LT(double(u1 - u0), 0.65 * double(v1 - v0));
}

TEST(Patches, FootprintHoldsWhereItsBoundIsTightest) {
  // tp_footprint_radii has least room to spare for a normal n = a A + b D between a patch axis A
  // and D (|a| about 0.4-0.55), a crossing at the rim point along b A - a D, and a direction on the
  // cone's edge toward +-A: the projection, the depth spread and the slant all add up along A
  // (a review measured 0.006 r to spare at theta = 0.02). On cells 400 times finer than the disc,
  // every such crossing must bin inside the range; a bound 3% short misses by about 30 cells.
  std::mt19937 g(37);
  std::uniform_real_distribution<float> U(-1.f, 1.f), U01(0.f, 1.f);
  float3 D = normalize(float3{0.3f, -0.2f, 1.f}), Uu, Vv;
  tp_basis(D, &Uu, &Vv);
  const float r = 0.2f, cell = r / 400.f;
  const int cells = 16000;
  const float corner = -0.5f * float(cells) * cell;
  int checked = 0;
  for (const float theta : {0.02f, 0.07f, 0.15f}) {
    SCOPED_TRACE("theta " + std::to_string(theta));
    const TpPatch p = one_slab_patch(D, Uu, Vv, theta, corner, corner, cell, cell, cells, cells, 0.1f);
    for (int i = 0; i < 30000; ++i) {
      const float3 A = i % 2 ? Uu : Vv;
      const float a = (0.3f + 0.35f * U01(g)) * (U(g) < 0 ? -1.f : 1.f), b = -std::sqrt(1.f - a * a);
      const float3 n = normalize(A * a + D * b);
      const float3 c = D * (p.Z.x + 1.5f * U(g)) + (Uu * U(g) + Vv * U(g)) * 1.5f;
      const float3 rim = normalize(A * b - D * a) * (U(g) < 0 ? -1.f : 1.f);
      const float3 x = c + rim * (r * (1.f - 1e-4f * U01(g)));
      const float slant = theta * 0.9999f;
      const float3 d = normalize(D * std::cos(slant) + A * (std::sin(slant) * (U(g) < 0 ? -1.f : 1.f)));
      if (dot(d, n) >= 0) continue;
      const float3 o = x - d * (0.01f + 2.f * U01(g));
      ASSERT_TRUE(bins_in_footprint(p, c, n, r, o, d)) << "i=" << i << " a=" << a;
      ++checked;
    }
  }
  EXPECT_GT(checked, 40000);
}

TEST(Patches, FootprintCoversCrossingsOfRaysFromFarAway) {
  // The binning point of a ray that starts far from its patch's plane carries the rounding of its
  // origin's coordinates and of the distance travelled: a few ulps of the scene's radius, which on
  // a 500-unit scene is more than the footprint's relative slack (1e-4) for a small disc near its
  // binning plane. The float disc test's crossing point rounds the same way, from the same origin
  // and nearly the same distance, so every crossing it accepts (rays aimed within 1e-3 r of the
  // rim, from origins up to 2.5 scene radii away, discs of 0.1 to 20 units within 2 units of the
  // plane) still bins inside the disc's cell range, with no absolute slack.
  const float R = 480.f;  // the scene radius (the bundled Cornell box's)
  std::mt19937 g(23);
  std::uniform_real_distribution<float> U(-1.f, 1.f), U01(0.f, 1.f);
  float3 D = normalize(float3{0.3f, -0.2f, 1.f}), Uu, Vv;
  tp_basis(D, &Uu, &Vv);
  const float theta = 0.2f;
  int checked = 0;
  for (const float cell : {0.05f, 1.f, 8.f})
    for (const float aspect : {1.f, 4.f}) {
      SCOPED_TRACE("cell " + std::to_string(cell) + ", aspect " + std::to_string(aspect));
      const int nu = int(std::ceil(2.f * R / cell)) + 2, nv = int(std::ceil(2.f * R / (cell * aspect))) + 2;
      const TpPatch p =
          one_slab_patch(D, Uu, Vv, theta, -R - cell, -R - cell * aspect, cell, cell * aspect, nu, nv, 0.3f * R);
      for (int i = 0; i < 100000; ++i) {
        // Centres near the binning plane, where the widening (and with it the relative slack) is least.
        float3 c = float3{U(g), U(g), U(g)} * (0.5f * R);
        c = c + D * (0.3f * R + 2.f * U(g) - dot(c, D));
        float3 n = random_unit(g);
        if (dot(n, D) > 0) n = n * -1.f;
        const float r = 0.1f * std::pow(200.f, U01(g));
        float3 u, v;
        tp_basis(n, &u, &v);
        const float a = 3.14159265f * U(g), rad = r * (1.f + 1e-3f * U(g));
        const float3 x = c + (u * std::cos(a) + v * std::sin(a)) * rad;
        const float3 d = normalize(D + float3{U(g), U(g), U(g)} * std::tan(theta));
        if (std::acos(std::min(1.f, dot(d, D))) > theta * 0.999f || dot(d, n) >= 0) continue;
        const float back = R * 2.5f * U01(g);
        const float3 o = x - d * back;
        if (!tp_disc_crossing(o - c, d, 2.f * back + r, n, r * r, tp_plane_tolerance(1e-3f * r, c))) continue;
        ASSERT_TRUE(bins_in_footprint(p, c, n, r, o, d)) << "i=" << i << " r=" << r << " back=" << back;
        ++checked;
      }
    }
  EXPECT_GT(checked, 100000);
}

// The boundary correction (paper 3.6.2) computes the reachable part of a disc only where the
// crossing segment's origin plane cuts it; elsewhere the segment takes the whole disc. Over random
// discs and origin planes (each with a crossing point on the plane's positive side, as a real
// crossing has), the skipped cases must be exactly those whose reachable part is the whole disc,
// and the computed ones must match the circular segment in double precision.
TEST(BoundaryCorrection, AreaIsComputedOnlyWhereTheOriginPlaneCutsTheDisc) {
  std::mt19937 g(11);
  std::uniform_real_distribution<float> U(-1.f, 1.f);
  const float r = 0.3f;
  int skipped = 0, computed = 0;
  for (int it = 0; it < 20000; ++it) {
    const float3 n = random_unit(g), no = random_unit(g);
    const float3 oc = float3{U(g), U(g), U(g)} * 0.6f;  // a point of the origin plane, from the centre
    float3 u, v;
    tp_basis(n, &u, &v);
    const float a = std::sqrt(std::fabs(U(g))) * r, phi = 3.14159265f * U(g);
    const float3 q = u * (a * std::cos(phi)) + v * (a * std::sin(phi));  // the crossing point
    if (!(dot(q - oc, no) > 0.f)) continue;
    const TpSectors none{nullptr, nullptr};
    const float got = tp_reachable_area(n, u, v, TP_NO_CLIP, r, oc, no, r, &none);
    // Double-precision reference: the disc's part on the positive side of the line where the
    // planes meet, at signed distance delta from the centre.
    const double sc = -(double(oc.x) * no.x + double(oc.y) * no.y + double(oc.z) * no.z);
    const double nn = double(no.x) * n.x + double(no.y) * n.y + double(no.z) * n.z;
    const double gl = std::sqrt(std::max(0.0, 1.0 - nn * nn));
    const double delta = sc / gl, x = std::clamp(delta / r, -1.0, 1.0);
    const double ref = double(r) * r * (std::acos(-x) + x * std::sqrt(1 - x * x));
    if (got < 0.f) {
      ++skipped;
      ASSERT_NEAR(ref, M_PI * r * r, 1e-4 * r * r) << "skipped a plane that cuts the disc, it " << it;
    } else {
      ++computed;
      ASSERT_NEAR(got, ref, 2e-4 * r * r) << "it " << it;
    }
  }
  EXPECT_GT(skipped, 1000);
  EXPECT_GT(computed, 1000);
}
