// Issue 42: the corrections against an independent double-precision oracle
// (tests/correction_oracle.h). The per-vertex crossings, sums, squares, first moments, direction sums, corrected
// crossings and irradiance of the estimator on the CPU and on PoCL, for each of the eight
// combinations of the three corrections the CLI switches (--no-concave-fix, --no-boundary-fix,
// --no-crease-fix), on five small cases: the furnace box of six meshes (creases between meshes)
// and of one (the concave correction at its edges), the sphere furnace half inside a black shell
// (the concave correction's near-plane and second-hit conditions), a random triangle soup with
// both sides of every vertex estimated, and synthetic discs with synthetic free regions and
// segments (factors at the cap, planes through the centre of clipped regions). Also the pieces
// on their own: the sectors, the boundary factor against Monte Carlo, the fit's row.
#include <gtest/gtest.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cstdio>
#include <random>

#include "common/vec.h"
#include "correction_oracle.h"
#include "estimate/moment_fit.h"
#include "estimate_helper.h"
#include "estimate_vertex.h"
#include "solve/sides.h"
#include "testkit/scene_gen.h"

using namespace tpde;
using namespace tpde::dev;
namespace C = tpde::test::corr;

namespace {

// Monte Carlo errors and rounding are compared at 6 standard deviations: 2e-9 two-sided per
// comparison, for the ~10^6 comparisons of the suite (the draws are seeded: it passes or fails
// the same way every run).
constexpr double kZ = 6;
// Float Kahan sums against double: each term w f is rounded once (FLT_EPSILON / 2 relative) and
// the compensated sum adds at most 2 FLT_EPSILON of its value; 4 FLT_EPSILON of the sum of |terms|
// covers both.
constexpr double kFloatSum = 4 * FLT_EPSILON;

float3 random_unit(std::mt19937& g) {
  std::normal_distribution<float> N;
  for (;;) {
    const float3 d{N(g), N(g), N(g)};
    const float l = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    if (l > 1e-3f) return float3{d.x / l, d.y / l, d.z / l};
  }
}

// Free radii of a disc of radius r (TP_SECTORS of them) as the crease probes make them: each
// sector's nearest blocker along its mid-line and its two edges. Kind 0: none (a whole disc);
// 1: one wall at distance `d0` with normal angle a0; 2: two walls (a corner); 3: random radii;
// 4: a crevice (every radius under r / 5: a free region under a sixteenth of the disc).
std::vector<float> free_radii(int kind, float r, std::mt19937& g) {
  std::uniform_real_distribution<double> U(0, 1);
  const double a0 = 2 * M_PI * U(g), d0 = (0.02 + 0.98 * U(g)) * r;
  const double a1 = a0 + M_PI / 2 + U(g) * M_PI / 2, d1 = (0.02 + 0.98 * U(g)) * r;
  std::vector<float> rho(TP_SECTORS, r);
  for (int k = 0; k < TP_SECTORS; ++k) {
    double best = r;
    const double e0 = C::boundary_angle(k), e1 = C::boundary_angle(k + 1);
    for (double a : {e0, 0.5 * (e0 + e1), e1}) {
      auto wall = [&](double normal, double dist) {
        const double c = std::cos(a - normal);
        if (c > 1e-9) best = std::min(best, dist / c);
      };
      if (kind == 1 || kind == 2) wall(a0, d0);
      if (kind == 2) wall(a1, d1);
    }
    if (kind == 3) best = r * (0.05 + 0.95 * U(g));
    if (kind == 4) best = r * 0.2 * U(g);
    rho[size_t(k)] = float(best);
  }
  return rho;
}

// The sphere furnace (16 rings of 32 segments, radius 1, Le = 1, rho = 0.5) with a black shell 1%
// larger, its own mesh, around its lower half: there the segments that leave the sphere hit the
// shell just beyond (their t2), so the concave correction's second-hit condition decides the
// crossings of the tangent discs (without a shell every t2 is kNoHit and the condition always
// holds); on the upper half, where nothing stops them, the near-plane condition decides some.
std::string write_shelled_sphere(const std::filesystem::path& dir) {
  const int rings = 16, segments = 32;
  std::vector<P3> pos{{0, 1, 0}, {0, -1, 0}};
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double th = M_PI * i / rings, ph = 2 * M_PI * j / segments;
      pos.push_back({std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)});
    }
  auto ring = [&](int i, int j) { return 2 + (i - 1) * segments + (j % segments); };
  std::vector<std::array<int, 3>> tris;
  for (int j = 0; j < segments; ++j) {
    tris.push_back({0, ring(1, j), ring(1, j + 1)});
    tris.push_back({1, ring(rings - 1, j + 1), ring(rings - 1, j)});
    for (int i = 1; i + 1 < rings; ++i) {
      tris.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      tris.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  }
  std::vector<P3> nrm, shell;
  for (const P3& q : pos)
    nrm.push_back({-q[0], -q[1], -q[2]}), shell.push_back({1.01 * q[0], 1.01 * q[1], 1.01 * q[2]});
  ObjBuilder b;
  b.material("wall", {0.5, 0.5, 0.5}, {1, 1, 1});
  b.group("sphere", "wall");
  b.mesh(pos, nrm, tris, {0, 0, 0});
  b.material("black", {0, 0, 0});
  b.group("shell", "black");
  std::vector<std::array<int, 3>> lower;
  for (const auto& t : tris)
    if (pos[size_t(t[0])][1] + pos[size_t(t[1])][1] + pos[size_t(t[2])][1] < 0) lower.push_back(t);
  b.mesh(shell, nrm, lower, {0, 0, 0});  // a scaled copy: its faces lie outside the sphere's, parallel
  const std::string obj = (dir / "sphere.obj").string();
  b.write(obj);
  return obj;
}

// The area the product divides a side by: the free region's, floored at a sixteenth of the disc
// (disc_clip.cpp's free_area), in float as the clips hold it.
float divided_area(const std::vector<float>& rho, float r) {
  const std::vector<float4> dirs = sector_directions();
  double a = 0;
  for (int k = 0; k < TP_SECTORS; ++k) a += 0.5 * double(rho[size_t(k)]) * rho[size_t(k)] * dirs[size_t(k)].z;
  return float(std::max(a, M_PI * double(r) * r / 16));
}

}  // namespace

// The oracle's sectors are the product's: the boundary angles equal sector_boundary_angle, and
// tp_sector (the kernel's diamond-angle division) puts points in the sector the angle search
// finds, except within 1e-6 rad of a boundary (rounding's call).
TEST(CorrectionOracle, SectorsAreTheDiamondAngleSteps) {
  for (int k = 0; k <= TP_SECTORS; ++k) EXPECT_NEAR(C::boundary_angle(k), sector_boundary_angle(k), 1e-12) << k;
  std::mt19937 g(3);
  std::uniform_real_distribution<double> U(0, 2 * M_PI), E(-6, 3);
  int checked = 0, near = 0;
  for (int i = 0; i < 200000; ++i) {
    const double a = U(g), m = std::pow(10.0, E(g));
    const float qu = float(m * std::cos(a)), qv = float(m * std::sin(a));
    const double ad = C::angle_of(qu, qv);
    const auto& b = C::boundaries();
    const int k = C::sector_at(ad);
    if (ad - b[size_t(k)] < 1e-6 || b[size_t(k) + 1] - ad < 1e-6) {
      ++near;
      continue;
    }
    ASSERT_EQ(tp_sector(qu, qv), k) << "at (" << qu << ", " << qv << "), angle " << ad;
    ++checked;
  }
  // The axes and diagonals' own points, exactly on boundaries or mid-sector: the kernel's sector
  // holds the angle (its lower boundary included).
  for (auto [qu, qv] :
       std::vector<std::pair<float, float>>{{1, 0}, {0, 1}, {-1, 0}, {0, -1}, {1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
    const double ad = C::angle_of(qu, qv);
    const int k = tp_sector(qu, qv);
    EXPECT_LE(C::boundaries()[size_t(k)] - 1e-12, ad) << qu << ", " << qv;
    EXPECT_LT(ad, C::boundaries()[size_t(k) + 1] + 1e-12) << qu << ", " << qv;
  }
  EXPECT_GT(checked, 199000);
  EXPECT_LT(near, 200);
}

// tp_boundary_factor against the Monte Carlo reachable area: whole discs, one wall, a corner,
// random radii and crevices; origin planes from behind the centre to past the free region. Where
// the plane misses the free region by the documented rule, -1; where the centre lies behind it by
// more than eps, 0; else free area / reachable area capped at min(4, 16 area / (pi r^2)), within
// 6 Monte Carlo standard deviations (65,536 points: 0.4% at half the region reached) plus the
// allowance of the product's sector rule for clipped sides (C::sector_rule_bound; 0 for whole
// discs, whose part is the circular segment) and float rounding. The sector rule's actual
// deviation is printed.
TEST(CorrectionOracle, BoundaryFactorMatchesMonteCarlo) {
  std::mt19937 g(42);
  std::uniform_real_distribution<double> U(0, 1);
  const std::vector<float4> dirs = sector_directions();
  const float r = 0.3f, eps = 1e-3f * r;
  const int samples = 1 << 15;
  int minus_one = 0, zero = 0, computed = 0, capped = 0, undecided = 0;
  double worst_whole = 0, worst_clipped = 0, worst_used = 0;  // |b - f| / sigma (whole), / f (clipped), / tolerance
  for (int it = 0; it < 1500; ++it) {
    const int kind = it % 5;
    const float3 n = random_unit(g), no = random_unit(g);
    float3 u, v;
    tp_basis(n, &u, &v);
    const std::vector<float> rho = kind == 0 ? std::vector<float>(TP_SECTORS, r) : free_radii(kind, r, g);
    const float area = kind == 0 ? float(M_PI) * r * r : divided_area(rho, r);
    float rmax = 0;
    for (float x : rho) rmax = std::max(rmax, x);
    const TpSectors sec{rho.data(), dirs.data()};
    C::Disc D = C::make_disc(float3{0, 0, 0}, n, r, 0, false);
    D.side[0] = C::make_side(r, kind == 0 ? nullptr : rho.data(), area);
    // A plane through oc with normal no, at signed distance delta (in units of rmax) from the centre
    // along the disc: from behind the centre to beyond the region, a few nearly parallel.
    const double gl = C::norm(C::v3(no) - D.n * C::dot(C::v3(no), D.n));
    const double delta = (-0.15 + 1.3 * U(g)) * rmax;
    const float3 lateral =
        float3{U(g) < 0.5f ? 1.f : -1.f, 0, 0} * float(0.5 * r * U(g));  // |oc| varies along the plane
    const float3 oc = no * float(-delta * gl) + (lateral - no * (lateral.x * no.x));
    const C::Plane P = C::origin_plane(D, C::v3(oc), C::v3(no));
    const float b = tp_boundary_factor(n, u, v, kind == 0 ? TP_NO_CLIP : 0u, rmax, area, oc, no, r, eps, &sec);
    const C::T3 cuts = C::plane_cuts(D.side[0], P, 1e-7), behind = C::centre_behind(P, eps, 1e-7);
    if (cuts == C::T3::U || (cuts == C::T3::T && behind == C::T3::U)) {
      ++undecided;
      continue;
    }
    if (cuts == C::T3::F) {
      ASSERT_EQ(b, -1.f) << "it " << it << ": the plane misses the free region (delta " << P.sc / P.gl << ", rmax "
                         << rmax << ")";
      ++minus_one;
      continue;
    }
    if (behind == C::T3::T) {
      ASSERT_EQ(b, 0.f) << "it " << it << ": the centre lies behind the origin plane";
      ++zero;
      continue;
    }
    C::Rng rng{uint64_t(it) + 1};
    const C::Factor x = C::factor_estimate(D.side[0], r, P, samples, rng);
    const double tol = kZ * x.sigma + x.bias;
    ASSERT_NEAR(b, x.f, tol) << "it " << it << " kind " << kind << ": reached fraction " << x.p << ", sigma " << x.sigma
                             << ", allowance " << x.bias;
    if (kind == 0)
      worst_whole = std::max(worst_whole, std::fabs(b - x.f) / std::max(x.sigma, 1e-12));
    else
      worst_clipped = std::max(worst_clipped, std::fabs(b - x.f) / x.f);
    worst_used = std::max(worst_used, std::fabs(b - x.f) / tol);
    ++computed;
    capped += x.f >= C::factor_cap(D.side[0], r);
  }
  std::printf(
      "boundary factor: %d computed (%d at the cap), %d -1, %d 0, %d undecided; |b - f| up to %.1f sigma on whole "
      "discs, %.2f%% of f on clipped ones (the sector rule), %.2f of the tolerance\n",
      computed, capped, minus_one, zero, undecided, worst_whole, 100 * worst_clipped, worst_used);
  EXPECT_GT(computed, 1000);
  EXPECT_GT(capped, 20);
  EXPECT_GT(minus_one, 100);
  EXPECT_GT(zero, 50);
  EXPECT_LE(worst_whole, kZ);
}

// The fit's row (moment_fit_row) against the oracle's: moments by quadrature, the row by Gaussian
// elimination, on synthetic free regions and on the clips of the box and sphere scenes, with the
// same rules (none under a sixteenth of the disc or beyond variance factor 16). And the area each
// clipped side is divided by: its free region's, floored at a sixteenth of the disc.
TEST(CorrectionOracle, FitRowsMatchQuadrature) {
  std::mt19937 g(9);
  const float r = 0.25f;
  int fitted = 0, none = 0;
  auto check = [&](const std::vector<float>& rho, float radius, const std::string& what) {
    const std::array<double, 3> got = moment_fit_row(rho, radius);
    const C::Side S = C::make_side(radius, rho.data(), 0);
    const std::array<double, 3> want = C::fit_row(S, radius);
    const double scale = std::max({std::fabs(want[0]), std::fabs(want[1]), std::fabs(want[2]), 1e-300});
    for (int k = 0; k < 3; ++k)
      ASSERT_NEAR(got[size_t(k)], want[size_t(k)], 1e-6 * scale) << what << " row[" << k << "]";
    (want[0] > 0 ? fitted : none) += 1;
  };
  for (int it = 0; it < 500; ++it) check(free_radii(it % 5, r, g), r, "synthetic " + std::to_string(it));
  check(std::vector<float>(TP_SECTORS, r), r, "whole");
  auto dir = test::scratch_dir("corr-fit");
  FurnaceBox fb;
  fb.six_meshes = true;
  write_furnace_box((dir / "b.obj").string(), fb);
  write_sphere_furnace((dir / "s.obj").string(), SphereFurnace{});
  size_t clipped = 0;
  for (const char* name : {"b.obj", "s.obj"}) {
    LoadResult lr = load_obj((dir / name).string());
    Tracer tracer(lr.scene);
    SampleMesh m = build_sample_mesh(lr.scene);
    const DiscClips clips = compute_disc_clips(tracer, m, 0.1f, 30.f, std::vector<uint8_t>(m.size(), 1));
    for (const ClipSide* side : {&clips.front, &clips.back})
      for (size_t v = 0; v < m.size(); ++v) {
        if (side->offset[v] == TP_NO_CLIP) continue;
        const std::vector<float> rho(clips.radii.begin() + side->offset[v],
                                     clips.radii.begin() + side->offset[v] + TP_SECTORS);
        check(rho, clips.radius[v], std::string(name) + " vertex " + std::to_string(v));
        const C::Side S = C::make_side(clips.radius[v], rho.data(), 0);
        ASSERT_NEAR(side->area[v], std::max(S.region, M_PI * clips.radius[v] * clips.radius[v] / 16),
                    1e-6 * side->area[v]);
        // The product's own row is the one its sides carry.
        for (int k = 0; k < 3; ++k) ASSERT_EQ(side->fit[v][size_t(k)], moment_fit_row(rho, clips.radius[v])[size_t(k)]);
        ++clipped;
      }
  }
  EXPECT_GT(clipped, 100u);
  EXPECT_GT(fitted, 200);
  EXPECT_GT(none, 50);
}

namespace {

struct OracleCase {
  std::string scene;  // box6, box1, sphere, soup, synthetic
  bool concave, boundary, crease;
  std::string device;  // cpu, pocl
};
std::string case_name(const OracleCase& c) {
  std::string s = c.scene + "_" + c.device;
  if (!c.concave && !c.boundary && !c.crease) return s + "_none";
  if (c.concave) s += "_concave";
  if (c.boundary) s += "_boundary";
  if (c.crease) s += "_crease";
  return s;
}
void PrintTo(const OracleCase& c, std::ostream* os) { *os << case_name(c); }

std::vector<OracleCase> oracle_cases() {
  std::vector<OracleCase> out;
  for (const char* scene : {"box6", "box1", "sphere", "soup", "synthetic"})
    for (const char* device : {"cpu", "pocl"})
      for (int bits = 7; bits >= 0; --bits)
        out.push_back({scene, (bits & 1) != 0, (bits & 2) != 0, (bits & 4) != 0, device});
  return out;
}

// What a pass of the product gives, with the sides that turn its sums into irradiance.
struct Product {
  VertexSums sums;
  DiscSides sides;
};
Product run_product(Estimator& est, const SampleMesh& m, const Segments& segs, float r, float scene_radius,
                    const std::vector<float3>& tri_normals, const DiscClips& clips, uint32_t flags) {
  DiscSetup ds;
  ds.flags = flags;
  ds.buckets.radius = r;
  ds.buckets.scene_radius = scene_radius;
  ds.tile_size = 64;
  DiscEstimator de(est, m, clips, tri_normals, ds);
  Product p{VertexSums(m.size()), {}};
  PassCounters pc;
  de.add_pass(segs, p.sums, pc, "", {});
  p.sides.append(de, /*moment_fit=*/true);
  return p;
}

// A case's discs, segments and origin planes.
struct CaseData {
  SampleMesh m;
  Segments segs;
  DiscClips clips;
  std::vector<float3> tri_nf;  // the product's origin normals (Scene::face_normals)
  std::vector<C::V3> tri_n;    // the oracle's
  float r = 0.1f, scene_radius = 1;
  bool two_sided = false;
};

// Synthetic discs and segments, no scene: 160 discs of radius 0.1 at random points with random
// normals (three mesh ids), every other one two-sided; each side whole or clipped by the
// generators above (one wall, a corner, random radii, a crevice: free_radii); and per disc six
// origin planes tilted through or near its centre, with segments from points of those planes
// (each plane a triangle of its own) to random points of the disc, from either side. Their first
// hits land beyond the disc's plane or short of it (a third, on the disc's mesh half the time, some
// within a quarter radius of the plane), their second hits before the plane, past it or none.
// What the scenes rarely make: factors at the cap, planes through the centre of clipped regions,
// first hits in front of the plane on the vertex's own mesh with and without a second hit.
void synthetic(CaseData& S, bool crease) {
  std::mt19937 g(17);
  std::uniform_real_distribution<double> U(0, 1);
  const int nv = 160;
  const float r = S.r = 0.1f;
  S.scene_radius = 2.f;
  S.m = test::random_points(nv, 5, 1.f);
  for (int v = 0; v < nv; ++v) S.m.mesh[size_t(v)] = uint32_t(v % 3);
  std::vector<uint8_t> ts(static_cast<size_t>(nv));
  for (int v = 0; v < nv; ++v) ts[size_t(v)] = v % 2;
  S.two_sided = true;
  S.clips = whole_discs(S.m, r, ts);
  if (crease) {
    ClipSide* sides[2] = {&S.clips.front, &S.clips.back};
    for (int v = 0; v < nv; ++v)
      for (int side = 0; side < 2; ++side) {
        const int kind = (v / 2 + 2 * side) % 5;
        if (kind == 0 || (side && !ts[size_t(v)])) continue;
        const std::vector<float> rho = free_radii(kind, r, g);
        ClipSide& cs = *sides[side];
        cs.offset[size_t(v)] = uint32_t(S.clips.radii.size());
        cs.area[size_t(v)] = divided_area(rho, r);
        cs.fit[size_t(v)] = moment_fit_row(rho, r);
        ++cs.clipped;
        cs.fitted += cs.fit[size_t(v)][0] > 0;
        S.clips.radii.insert(S.clips.radii.end(), rho.begin(), rho.end());
      }
  }
  auto unit = [](C::V3 a) { return a * (1 / C::norm(a)); };
  for (int v = 0; v < nv; ++v) {
    const C::V3 c = C::v3(S.m.pos[size_t(v)]), n = C::v3(S.m.nrm[size_t(v)]);
    C::V3 u, w;
    C::basis(n, u, w);
    for (int j = 0; j < 6; ++j) {
      // A plane through p with normal pn: tilted from the disc's plane, through a point within
      // 0.6 r of the centre along the disc, up to 0.3 r off it.
      const double ea = 2 * M_PI * U(g);
      const C::V3 e = u * std::cos(ea) + w * std::sin(ea);
      const C::V3 pn = unit(n * (2 * U(g) - 1) + e * (0.2 + U(g)));
      const C::V3 p = c + e * ((2 * U(g) - 1) * 0.6 * r) + n * ((2 * U(g) - 1) * 0.3 * r);
      const C::V3 t0 = unit(C::cross(pn, std::fabs(pn.x) < 0.9 ? C::V3{1, 0, 0} : C::V3{0, 1, 0})),
                  t1 = C::cross(pn, t0);
      const uint32_t tri = uint32_t(S.tri_nf.size());
      S.tri_nf.push_back(float3{float(pn.x), float(pn.y), float(pn.z)});
      for (int k = 0; k < 40; ++k) {
        const C::V3 o = p + t0 * ((2 * U(g) - 1) * 0.4) + t1 * ((2 * U(g) - 1) * 0.4);
        const double ta = 2 * M_PI * U(g), tr = 1.1 * r * std::sqrt(U(g));
        const C::V3 x = c + u * (tr * std::cos(ta)) + w * (tr * std::sin(ta));
        const C::V3 d = unit(x - o);
        const double tx = C::norm(x - o);  // to the disc's plane
        Segment s{};
        for (int q = 0; q < 3; ++q)
          s.o[q] = float(q == 0 ? o.x : q == 1 ? o.y : o.z), s.d[q] = float(q == 0 ? d.x : q == 1 ? d.y : d.z);
        const double h = U(g);
        s.t1 = float(h < 0.35 ? tx * (0.85 + 0.15 * U(g)) : tx * (1.02 + U(g)));
        const double h2 = U(g);
        s.t2 = h2 < 0.3 ? kNoHit : float(h2 < 0.65 ? s.t1 + (tx - s.t1) * U(g) : tx * (1.05 + U(g)));
        if (s.t2 < s.t1) s.t2 = s.t1;
        s.hit_mesh = U(g) < 0.5 ? uint32_t(v % 3) : uint32_t((v + 1) % 3);
        s.origin_tri = U(g) < 0.9 ? tri : kNoTri;
        s.w[0] = float(0.5 + U(g)), s.w[1] = 0.8f * s.w[0], s.w[2] = 0.6f * s.w[0];
        S.segs.push_back(s);
      }
    }
  }
  for (const float3& f : S.tri_nf) S.tri_n.push_back(C::v3(f));
}

void traced(CaseData& S, const OracleCase& c) {
  auto dir = test::scratch_dir("corr-oracle-" + case_name(c));
  std::string obj = (dir / "scene.obj").string();
  uint64_t photons = 40000;
  if (c.scene == "box6" || c.scene == "box1") {
    FurnaceBox fb;
    fb.six_meshes = c.scene == "box6";
    write_furnace_box(obj, fb);
  } else if (c.scene == "sphere") {
    obj = write_shelled_sphere(dir);
    S.r = 0.15f;
  } else {
    obj = test::write_soup(dir, 60, 21);
    photons = 100000;
    S.two_sided = true;
  }
  const LoadResult lr = load_obj(obj);
  const Scene& s = lr.scene;
  if (c.scene == "soup") S.r = 0.04f * s.radius;
  S.scene_radius = s.radius;
  Tracer tracer(s);
  S.segs = test::trace_photons(tracer, photons, 7);
  S.m = build_sample_mesh(s);
  const std::vector<uint8_t> ts(S.m.size(), S.two_sided);
  S.clips = c.crease ? compute_disc_clips(tracer, S.m, S.r, 30.f, ts) : whole_discs(S.m, S.r, ts);
  S.tri_nf = s.face_normals();
  S.tri_n = C::origin_normals(s);
}

class CorrectionOracleSums : public ::testing::TestWithParam<OracleCase> {};

}  // namespace

TEST_P(CorrectionOracleSums, MatchTheOracle) {
  const OracleCase& c = GetParam();
  if (c.device == "pocl") TPDE_SKIP_WITHOUT_POCL();
  const auto t0 = std::chrono::steady_clock::now();
  CaseData setup;
  if (c.scene == "synthetic")
    synthetic(setup, c.crease);
  else
    traced(setup, c);
  const SampleMesh& m = setup.m;
  const Segments& segs = setup.segs;
  const DiscClips& clips = setup.clips;
  const std::vector<C::V3>& tri_n = setup.tri_n;
  const bool two_sided = setup.two_sided;
  // The flags the solve sets for these options (disc_setup): TP_CONCAVE_NEAR with both the concave
  // and the crease correction.
  const uint32_t flags = (c.concave ? TP_CONCAVE_FIX : 0u) | (c.concave && c.crease ? TP_CONCAVE_NEAR : 0u) |
                         (c.boundary ? TP_BOUNDARY_FIX : 0u) | TP_DIRECTIONS;
  std::unique_ptr<Estimator> est =
      c.device == "cpu" ? make_cpu_estimator() : make_cl_estimator(DeviceSpec::parse("pocl"));
  const Product P = run_product(*est, m, segs, setup.r, setup.scene_radius, setup.tri_nf, clips, flags);
  const double t_product = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  C::Settings st;
  st.concave = c.concave, st.near = c.concave && c.crease, st.boundary = c.boundary;
  st.tie = 1e-6 * setup.scene_radius;
  std::vector<C::VertexResult> res(m.size());
  std::vector<C::Disc> discs(m.size());
  tbb::parallel_for(size_t(0), m.size(), [&](size_t v) {
    C::Disc& D = discs[v];
    D = C::make_disc(m.pos[v], m.nrm[v], clips.radius[v], m.mesh[v], clips.two_sided[v] != 0);
    const ClipSide* sides[2] = {&clips.front, &clips.back};
    for (int k = 0; k < 2; ++k) {
      const uint32_t off = sides[k]->offset[v];
      D.side[k] =
          C::make_side(clips.radius[v], off == TP_NO_CLIP ? nullptr : clips.radii.data() + off, sides[k]->area[v]);
    }
    res[v] = C::evaluate(segs, tri_n, D, st, v);
  });

  // Per vertex and side: crossings within the ambiguous count; each sum within kZ Monte Carlo
  // standard deviations, the product's allowance (its sector rule and float factor), the
  // ambiguous crossings' largest weight and kFloatSum of the sum of |terms|; the irradiance the
  // solve makes of the sums (sides.h: the fit at fitted sides) within what those tolerances give.
  int failures = 0;
  long hits = 0, ambiguous = 0, corrected = 0, mc_planes = 0, concave_only = 0, capped = 0, back_hits = 0, by_t2 = 0,
       by_near = 0;
  long clipped_sides = 0, fitted_sides = 0;
  double worst[5] = {0, 0, 0, 0, 0};  // |got - oracle| / tolerance: sums, squares, moments, irradiance, crossings
  auto fail = [&](size_t v, int side, const std::string& what) {
    if (++failures <= 12)
      ADD_FAILURE() << case_name(c) << " vertex " << v << (side ? " back" : " front") << ": " << what;
  };
  bool clean = true;  // the side has no ambiguous crossing: its margin goes into `worst`
  auto within = [&](double got, double want, double tol, int kind) {
    if (clean) worst[kind] = std::max(worst[kind], std::fabs(got - want) / std::max(tol, 1e-300));
    return std::fabs(got - want) <= tol;
  };
  for (size_t v = 0; v < m.size(); ++v) {
    long corr_got = long(P.sums.corrected[v]), corr_want = 0, corr_slack = 0;
    for (int side = 0; side < 2; ++side) {
      const C::SideResult& R = res[v].side[side];
      const C::Side& S = discs[v].side[side];
      const SideSums& got_side = P.sums.side(v, side != 0);
      const uint64_t got_hits = got_side.hits;
      const auto &sum = got_side.sum, &sq = got_side.sq, &mu = got_side.mom_u, &mv = got_side.mom_v;
      hits += R.hits, ambiguous += R.ambiguous, mc_planes += R.mc_planes, concave_only += R.concave_only;
      capped += R.capped, by_t2 += R.blocked_by_t2, by_near += R.blocked_by_near;
      if (side) back_hits += R.hits;
      corr_want += R.corrected, corr_slack += R.corrected_ambiguous + R.ambiguous;
      clean = R.ambiguous == 0;
      if (!within(double(got_hits), R.hits, R.ambiguous + 0.5, 4))
        fail(v, side,
             "crossings " + std::to_string(got_hits) + ", oracle " + std::to_string(R.hits) + " (" +
                 std::to_string(R.ambiguous) + " ambiguous)");
      std::array<double, 3> tol_s{}, tol_u{}, tol_v{};
      for (size_t k = 0; k < 3; ++k) {
        tol_s[k] = kZ * std::sqrt(R.var_sum[k]) + R.bias_sum[k] + R.slack[k] + kFloatSum * R.mag[k] + 1e-30;
        const double tol_q =
            kZ * std::sqrt(R.var_sq[k]) + R.bias_sq[k] + R.slack_sq[k] + 2 * kFloatSum * R.mag_sq[k] + 1e-30;
        if (!within(sum[k], R.sum[k], tol_s[k], 0))
          fail(v, side,
               "sum[" + std::to_string(k) + "] " + std::to_string(sum[k]) + ", oracle " + std::to_string(R.sum[k]) +
                   " +- " + std::to_string(tol_s[k]));
        if (!within(sq[k], R.sq[k], tol_q, 1))
          fail(v, side,
               "squares[" + std::to_string(k) + "] " + std::to_string(sq[k]) + ", oracle " + std::to_string(R.sq[k]) +
                   " +- " + std::to_string(tol_q));
        // The first moments: a whole side has none; a clipped one sums w f qu / r and w f qv / r
        // (|q| / r < 1, so its ambiguous crossings and float terms are bounded by the sum's).
        tol_u[k] =
            kZ * std::sqrt(R.var_mu[k]) + R.bias_mu[k] + R.slack[k] + kFloatSum * R.mag[k] + R.mom_round[k] + 1e-30;
        tol_v[k] =
            kZ * std::sqrt(R.var_mv[k]) + R.bias_mv[k] + R.slack[k] + kFloatSum * R.mag[k] + R.mom_round[k] + 1e-30;
        const DirSums& got_dir = side ? P.sums.dir_back[v] : P.sums.dir[v];
        for (size_t a = 0; a < 3; ++a)
          if (!within(got_dir.m[a][k], R.dir[a][k], tol_s[k], 0))
            fail(v, side,
                 "direction sum[" + std::to_string(a) + "][" + std::to_string(k) + "] " +
                     std::to_string(got_dir.m[a][k]) + ", oracle " + std::to_string(R.dir[a][k]) + " +- " +
                     std::to_string(tol_s[k]));
        if (!within(mu[k], R.mu[k], tol_u[k], 2) || !within(mv[k], R.mv[k], tol_v[k], 2))
          fail(v, side,
               "moments[" + std::to_string(k) + "] (" + std::to_string(mu[k]) + ", " + std::to_string(mv[k]) +
                   "), oracle (" + std::to_string(R.mu[k]) + ", " + std::to_string(R.mv[k]) + ") +- (" +
                   std::to_string(tol_u[k]) + ", " + std::to_string(tol_v[k]) + ")");
      }
      // The irradiance (power 1): the fit's a = max(0, c0 S + cu Su + cv Sv) / r^2 with the oracle's
      // own row where it fits, else S / area.
      if (side && !discs[v].two_sided) continue;
      clipped_sides += S.clipped;
      const std::array<double, 3> row = S.clipped ? C::fit_row(S, discs[v].r) : std::array<double, 3>{0, 0, 0};
      fitted_sides += row[0] > 0;
      std::array<double, 3> e_front, e_back;
      vertex_irradiance(P.sums, P.sides, v, 1.0, e_front, e_back);
      const auto& e = side ? e_back : e_front;
      const double r2 = discs[v].r * discs[v].r;
      for (size_t k = 0; k < 3; ++k) {
        double want, tol;
        if (row[0] > 0) {
          const double a = row[0] * R.sum[k] + row[1] * R.mu[k] + row[2] * R.mv[k];
          want = std::max(0.0, a) / r2;
          // The rows agree to 1e-6 of their size (FitRowsMatchQuadrature).
          tol = (std::fabs(row[0]) * tol_s[k] + std::fabs(row[1]) * tol_u[k] + std::fabs(row[2]) * tol_v[k] +
                 1e-6 * std::max({std::fabs(row[0]), std::fabs(row[1]), std::fabs(row[2])}) *
                     (std::fabs(R.sum[k]) + std::fabs(R.mu[k]) + std::fabs(R.mv[k]) + tol_s[k])) /
                r2;
        } else {
          want = R.sum[k] / S.area;
          tol = tol_s[k] / S.area;
        }
        if (!within(e[k], want, tol + 1e-30, 3))
          fail(v, side,
               "irradiance[" + std::to_string(k) + "] " + std::to_string(e[k]) + ", oracle " + std::to_string(want) +
                   " +- " + std::to_string(tol) + (row[0] > 0 ? " (fitted)" : ""));
      }
    }
    corrected += corr_want;
    clean = corr_slack == 0;
    if (!within(double(corr_got), double(corr_want), double(corr_slack) + 0.5, 4))
      fail(v, 0,
           "corrected crossings " + std::to_string(corr_got) + ", oracle " + std::to_string(corr_want) + " (+-" +
               std::to_string(corr_slack) + ")");
  }
  const double t_all = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "%s: %zu vertices, %ld crossings (%ld ambiguous, %ld back, %ld only by the concave rule, %ld refused for t2, %ld "
      "for the near rule), %ld corrected "
      "(%ld Monte Carlo planes, %ld at the cap), %ld clipped sides (%ld fitted); worst |got - oracle| / tolerance "
      "where no crossing is ambiguous: sums %.3f, squares %.3f, moments %.3f, irradiance %.3f, counts %.3f; %.2f s "
      "(product %.2f s)\n",
      case_name(c).c_str(), m.size(), hits, ambiguous, back_hits, concave_only, by_t2, by_near, corrected, mc_planes,
      capped, clipped_sides, fitted_sides, worst[0], worst[1], worst[2], worst[3], worst[4], t_all, t_product);
  EXPECT_EQ(failures, 0) << failures << " mismatches (the first 12 above)";
  // The case exercises what it switches on.
  // Inside the sphere nothing reaches a tangent disc without the concave correction (paper 3.6.1).
  if (c.scene == "sphere" && !c.concave) {
    EXPECT_LT(hits, 100);
  } else {
    EXPECT_GT(hits, 5000);
  }
  EXPECT_LT(ambiguous, hits / 200 + 5);
  if (two_sided) {
    EXPECT_GT(back_hits, 1000);
  }
  if (c.boundary && !(c.scene == "sphere" && !c.concave)) {
    EXPECT_GT(corrected, 1000);
  }
  if (c.crease && c.scene != "sphere") {
    EXPECT_GE(fitted_sides, 10);
  }
  // Crossings the concave rule admits: inside the sphere, and at the one-mesh box's edges below
  // the floor (those lie behind the crease, so the crease clip drops them again).
  if (c.concave && (c.scene == "sphere" || (c.scene == "box1" && !c.crease))) {
    EXPECT_GT(concave_only, 1000);
  }
  if (c.concave && (c.scene == "sphere" || c.scene == "synthetic")) {
    EXPECT_GT(by_t2, 1000) << "second hits must refuse crossings";
  }
  if (c.concave && c.scene == "synthetic") {
    EXPECT_GT(concave_only, 500);
  }
  if (c.boundary && c.crease && c.scene == "synthetic") {
    EXPECT_GT(capped, 10) << "factors at the cap";
  }
  if (c.concave && c.crease && (c.scene == "sphere" || c.scene == "synthetic")) {
    EXPECT_GT(by_near, 20) << "first hits beyond a quarter radius must be refused";
  }
}

INSTANTIATE_TEST_SUITE_P(Corrections, CorrectionOracleSums, ::testing::ValuesIn(oracle_cases()),
                         [](const auto& info) { return case_name(info.param); });
