// --refine auto (host/scene/adaptive_refine.h, host/solve/refinement.cpp): the
// refined mesh is conforming (no T-junctions, every edge in at most two triangles, each mesh's
// area kept), the same seed gives the same mesh and values whatever the thread count, the new
// vertices read what a solve on the refined mesh reads (the same crossings at every vertex, the
// same irradiance up to float summation order), the passes kept for its rounds give what tracing
// them again gives, bit for bit, the vertex budget holds, and --refine none keeps the mesh as
// loaded. tpde-cl refines by default.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <set>

#include <tpde/solution.h>
#include "common/vec.h"
#include "estimate/moment_fit.h"
#include "output/ply_reader.h"
#include "scene/adaptive_refine.h"
#include "solve/refinement.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

Options refine_options(uint64_t photons = 200000) {
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.device = DeviceSpec::parse("cpu");
  o.photons = photons;
  o.radius = 0.05;
  o.refine = Refine::Auto;
  return o;
}

// A light beside a wall over a floor whose quads are 0.5 wide: ten times the disc's radius.
std::string coarse_scene(const std::filesystem::path& dir) {
  LightBesideWall p;
  p.res = 4;
  const std::string obj = (dir / "coarse.obj").string();
  write_light_beside_wall(obj, p);
  return obj;
}

double tri_area(const SampleMesh& m, const std::array<uint32_t, 3>& t) {
  return 0.5 * double(length(cross(m.pos[t[1]] - m.pos[t[0]], m.pos[t[2]] - m.pos[t[0]])));
}

// Same values bit for bit, and the same mesh.
void expect_identical(const Solution& a, const Solution& b) {
  ASSERT_EQ(a.mesh.size(), b.mesh.size());
  ASSERT_EQ(a.mesh.tris, b.mesh.tris);
  for (size_t v = 0; v < a.mesh.size(); ++v) {
    ASSERT_EQ(a.mesh.pos[v].x, b.mesh.pos[v].x);
    ASSERT_EQ(a.mesh.pos[v].y, b.mesh.pos[v].y);
    ASSERT_EQ(a.mesh.pos[v].z, b.mesh.pos[v].z);
    ASSERT_EQ(a.irradiance[v], b.irradiance[v]) << "vertex " << v;
    ASSERT_EQ(a.irradiance_back[v], b.irradiance_back[v]) << "vertex " << v;
  }
}

// Rounds of refine_round on m in which every vertex disagrees with every other (only the edge
// length limits the splits), until one splits nothing; fails past 20 rounds.
void refine_disagreeing(SampleMesh& m, RefineCriterion& crit) {
  for (int round = 0; round < 64; ++round) {
    crit.value.resize(m.size());
    crit.sigma.assign(m.size(), 1e-3);
    for (size_t v = 0; v < m.size(); ++v) crit.value[v] = double(v % 2);
    if (refine_round(m, crit) == 0) break;
    ASSERT_LT(round, 20) << "the refinement does not stop";
  }
}

// No two vertices of m closer than `tol`.
void expect_apart(const SampleMesh& m, float tol) {
  for (size_t i = 0; i < m.size(); ++i)
    for (size_t j = 0; j < i; ++j) {
      const float3 dd = m.pos[i] - m.pos[j];
      EXPECT_GT(dot(dd, dd), tol * tol) << i << " " << j << " at " << m.pos[i].x << " " << m.pos[i].y;
    }
}

}  // namespace

// A zero-area triangle (three collinear vertices, as real files and conforming splits make) shows
// nothing and must not be split for its vertices' disagreement: its halves are collinear again,
// with their middles where vertices already are, so such a fan would take a new refinement round
// of a few vertices at the same places until the 64-round cap.
// Refining a strip of two real triangles and one collinear sliver beside them must stop, with no
// two vertices at one position.
TEST(Refine, ZeroAreaTrianglesAreNotSplit) {
  // On exact binary coordinates at the origin, and rotated and moved to (100.3, -47.1, 3.7), where
  // the collinear corner (a float midpoint) is off its line by the coordinates' rounding.
  for (const bool moved : {false, true}) {
    SCOPED_TRACE(moved ? "moved" : "at the origin");
    const float cs = std::cos(0.7f), sn = std::sin(0.7f);
    SampleMesh m;
    auto add = [&](float x, float y) {
      m.pos.push_back(moved ? float3{100.3f + 0.37f * (cs * x - sn * y), -47.1f + 0.37f * (sn * x + cs * y), 3.7f}
                            : float3{x, y, 0.f});
      m.nrm.push_back(float3{0.f, 0.f, 1.f});
      m.mesh.push_back(0), m.material.push_back(0);
      return uint32_t(m.pos.size() - 1);
    };
    const uint32_t a = add(0, 0), c = add(2, 0), d = add(0, 1), e = add(2, 1);
    m.pos.push_back((m.pos[a] + m.pos[c]) * 0.5f);  // b, the midpoint of a and c, in float
    m.nrm.push_back(float3{0.f, 0.f, 1.f});
    m.mesh.push_back(0), m.material.push_back(0);
    const uint32_t b = uint32_t(m.pos.size() - 1);
    m.tris = {{a, c, b}, {a, b, d}, {b, e, d}};  // a, c, b collinear: zero area
    m.uv.assign(m.tris.size(), {});
    RefineCriterion crit;
    crit.min_edge = moved ? 0.3f * 0.37f : 0.3f;
    crit.max_vertices = 10000;
    ASSERT_NO_FATAL_FAILURE(refine_disagreeing(m, crit));
    // No two vertices at one position, nor within 1e-5 of the strip's size of each other.
    expect_apart(m, (moved ? 0.37f : 1.f) * 1e-5f);
  }
}

// The same strip with the sliver's middle corner lifted off the line by 1/30 of min_edge: a sliver
// of real area whose long edge's midpoint lies beside that corner. Split for its vertices'
// disagreement, it would put new vertices that close to old ones, round after round. No vertex may
// come within a tenth of min_edge of another.
TEST(Refine, SliversWhoseMidpointLiesBesideACornerAreNotSplit) {
  SampleMesh m;
  auto add = [&](float x, float y) {
    m.pos.push_back(float3{x, y, 0.f});
    m.nrm.push_back(float3{0.f, 0.f, 1.f});
    m.mesh.push_back(0), m.material.push_back(0);
    return uint32_t(m.pos.size() - 1);
  };
  const float min_edge = 0.3f;
  const uint32_t a = add(0, 0), c = add(2, 0), d = add(0, 1), e = add(2, 1), b = add(1, min_edge / 30);
  m.tris = {{a, c, b}, {a, b, d}, {b, e, d}};
  m.uv.assign(m.tris.size(), {});
  RefineCriterion crit;
  crit.min_edge = min_edge;
  crit.max_vertices = 10000;
  ASSERT_NO_FATAL_FAILURE(refine_disagreeing(m, crit));
  EXPECT_GT(m.size(), 20u);  // the strip's two real triangles were refined
  expect_apart(m, 0.1f * min_edge);
}

TEST(Refine, ConformingMeshThatKeepsEveryMeshsArea) {
  auto dir = test::scratch_dir("refine-conform");
  const std::string obj = coarse_scene(dir);
  const LoadResult lr = load_obj(obj);
  Options none = refine_options();
  none.refine = Refine::None;
  const Solution before = solve(lr.scene, none);
  const Solution s = solve(lr.scene, refine_options());
  const SampleMesh& m = s.mesh;
  EXPECT_GT(m.size(), 4 * before.mesh.size());
  EXPECT_EQ(s.stats.refined_vertices, m.size() - before.mesh.size());
  EXPECT_GT(s.stats.refine_rounds, 1u);
  EXPECT_EQ(s.stats.vertices, m.size());
  EXPECT_EQ(s.stats.triangles, m.tris.size());
  // The old vertices come first, unchanged.
  for (size_t v = 0; v < before.mesh.size(); ++v) {
    ASSERT_EQ(m.pos[v].x, before.mesh.pos[v].x);
    ASSERT_EQ(m.pos[v].z, before.mesh.pos[v].z);
  }
  // Area per scene mesh, and each triangle wound like the surface it lies in.
  std::map<uint32_t, double> area0, area1;
  for (const auto& t : before.mesh.tris) area0[before.mesh.mesh[t[0]]] += tri_area(before.mesh, t);
  for (const auto& t : m.tris) {
    area1[m.mesh[t[0]]] += tri_area(m, t);
    const float3 n = cross(m.pos[t[1]] - m.pos[t[0]], m.pos[t[2]] - m.pos[t[0]]);
    EXPECT_GT(dot(n, m.nrm[t[0]]), 0.f);
    EXPECT_TRUE(m.mesh[t[0]] == m.mesh[t[1]] && m.mesh[t[0]] == m.mesh[t[2]]);
  }
  for (const auto& [mesh, a] : area0) EXPECT_NEAR(area1[mesh], a, 1e-5 * a) << "mesh " << mesh;
  // Every edge in at most two triangles (and interior ones in exactly two: a split edge shared by
  // a face that was not split would leave a T-junction, found below).
  std::map<std::pair<uint32_t, uint32_t>, int> uses;
  for (const auto& t : m.tris)
    for (int e = 0; e < 3; ++e) ++uses[std::minmax(t[e], t[(e + 1) % 3])];
  for (const auto& [edge, n] : uses) ASSERT_LE(n, 2);
  // No T-junction: no vertex of a mesh lies inside an edge of that mesh.
  for (const auto& [edge, n] : uses) {
    const float3 a = m.pos[edge.first], b = m.pos[edge.second], ab = b - a;
    const float l2 = dot(ab, ab);
    for (uint32_t w = 0; w < m.size(); ++w) {
      if (w == edge.first || w == edge.second || m.mesh[w] != m.mesh[edge.first]) continue;
      const float3 aw = m.pos[w] - a;
      const float t = dot(aw, ab) / l2;
      if (!(t > 1e-4f && t < 1 - 1e-4f)) continue;
      const float3 off = aw - ab * t;
      ASSERT_GT(dot(off, off), 1e-10f * l2) << "vertex " << w << " lies on edge " << edge.first << "-" << edge.second;
    }
  }
}

TEST(Refine, SameSeedSameMeshAndValuesForAnyThreadCount) {
  auto dir = test::scratch_dir("refine-determinism");
  const LoadResult lr = load_obj(coarse_scene(dir));
  auto run = [&](int threads) {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, threads);
    return solve(lr.scene, refine_options());
  };
  const Solution a = run(1), b = run(2), c = run(2);
  expect_identical(a, b);
  expect_identical(b, c);
}

class RefineDirect : public ::testing::TestWithParam<int> {};

// The new vertices are estimated from the segments kept (one pass) or traced again (passes): what a
// solve on the refined mesh gives them, crossing for crossing.
TEST_P(RefineDirect, NewVerticesReadWhatASolveOnTheRefinedMeshReads) {
  auto dir = test::scratch_dir("refine-direct");
  const LoadResult lr = load_obj(coarse_scene(dir));
  Options o = refine_options();
  o.passes = uint64_t(GetParam());
  const Solution s = solve(lr.scene, o);
  ASSERT_GT(s.stats.refined_vertices, 0u);
  Options d = o;
  d.refine = Refine::None;
  const Solution direct = solve_on(lr.scene, d, s.mesh);
  ASSERT_EQ(direct.mesh.size(), s.mesh.size());
  EXPECT_EQ(direct.hits, s.hits);
  EXPECT_EQ(direct.hits_back, s.hits_back);
  EXPECT_EQ(direct.disc_area, s.disc_area);
  // The sums differ only in order (the buckets of a round hold other vertices than a direct run's,
  // so a disc reads its rays in other cells): 1e-6, and at clipped discs the fit's amplification
  // (test_stability.cpp).
  const float whole = float(M_PI) * float(o.radius * o.radius);
  for (size_t v = 0; v < s.mesh.size(); ++v)
    for (int c = 0; c < 3; ++c) {
      const double rel = s.disc_area[v] < whole ? 2e-6 * kMaxFitVariance : 1e-6;
      ASSERT_NEAR(direct.irradiance[v][c], s.irradiance[v][c], rel * s.irradiance[v][c] + 1e-30) << "vertex " << v;
    }
}

INSTANTIATE_TEST_SUITE_P(Passes, RefineDirect, ::testing::Values(1, 3));

// A run of several passes (and of rounds) keeps the passes' segments for the refinement's rounds
// (issue 19): the same mesh and values bit for bit as tracing every pass again for every round, as
// the refinement did before, whatever the thread count; and only the passes not left in memory by
// the solve are traced again, once.
TEST(Refine, PassesKeptForTheRoundsGiveWhatTracingThemAgainGives) {
  auto dir = test::scratch_dir("refine-kept");
  const LoadResult lr = load_obj(coarse_scene(dir));
  auto run = [&](const Options& o, bool keep, int threads) {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, threads);
    set_refine_keeps_segments(keep);
    Solution s = solve(lr.scene, o);
    set_refine_keeps_segments(true);
    return s;
  };
  Options o = refine_options();
  o.passes = 3;
  const Solution again = run(o, false, 1), kept = run(o, true, 2);
  // The passes of a round: 3, or the Sobol photons' replicates where more (Options::replicates).
  const uint64_t p = kept.stats.passes;
  EXPECT_EQ(p, std::max<uint64_t>(3, o.sampler == Sampler::Sobol ? o.replicates : 1));
  ASSERT_GT(kept.stats.refine_rounds, 1u);
  EXPECT_EQ(kept.stats.refine_traced_passes, p - 1);
  EXPECT_EQ(kept.stats.refine_kept_passes, p);
  EXPECT_EQ(again.stats.refine_traced_passes, p * again.stats.refine_rounds);
  EXPECT_EQ(again.stats.refine_kept_passes, 0u);
  expect_identical(again, kept);
  EXPECT_EQ(again.hits, kept.hits);
  EXPECT_EQ(again.irradiance_stderr, kept.irradiance_stderr);
  // In rounds: a target the first round misses (its error, at N photons, over 0.85 of one round's)
  // and the second meets; slots in round-then-pass order.
  Options one = o;
  one.refine = Refine::None;
  Options r = o;
  r.target_error = 0.85 * solve(lr.scene, one).stats.error_rms;
  const Solution again_r = run(r, false, 2), kept_r = run(r, true, 1);
  ASSERT_GE(kept_r.stats.rounds, 2u);
  ASSERT_GT(kept_r.stats.refine_rounds, 0u);
  EXPECT_EQ(kept_r.stats.refine_traced_passes, p * kept_r.stats.rounds - 1);
  EXPECT_EQ(kept_r.stats.refine_kept_passes, p * kept_r.stats.rounds);
  expect_identical(again_r, kept_r);
  EXPECT_EQ(again_r.hits, kept_r.hits);
}

// With --direct rays a scene that reflects nothing stores no segment: the refinement traces no
// pass again (it traced all 4 every round, an empty pass reading as one not kept), and no vertex
// counts a crossing.
TEST(Refine, NoPassIsTracedAgainWhereNothingReflects) {
  auto dir = test::scratch_dir("refine-black");
  LightOverFloor lf;
  write_light_over_floor((dir / "lf.obj").string(), lf);
  const LoadResult lr = load_obj((dir / "lf.obj").string());
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.photons = 50000;
  o.refine = Refine::Auto;
  o.direct = Direct::Rays;
  const Solution s = solve(lr.scene, o);
  ASSERT_GT(s.stats.refine_rounds, 1u);
  EXPECT_EQ(s.stats.segments, 0u);
  EXPECT_EQ(s.stats.refine_traced_passes, 0u);
  EXPECT_EQ(s.hits, std::vector<uint64_t>(s.mesh.size(), 0u));
}

namespace {

// A unit square of two triangles (edges 1, the diagonal sqrt 2) whose corner 0 reads e0 and the
// others 1, each with standard error `sigma`; the vertices one round of `crit` adds.
size_t added_on_square(double e0, double sigma, RefineCriterion crit) {
  SampleMesh m;
  for (const float3 p : {float3{0, 0, 0}, float3{1, 0, 0}, float3{1, 1, 0}, float3{0, 1, 0}}) {
    m.pos.push_back(p);
    m.nrm.push_back(float3{0.f, 0.f, 1.f});
    m.mesh.push_back(0), m.material.push_back(0);
  }
  m.tris = {{0, 1, 2}, {0, 2, 3}};
  m.uv.assign(m.tris.size(), {});
  crit.value = {e0, 1, 1, 1};
  crit.sigma.assign(4, sigma);
  if (!crit.max_vertices) crit.max_vertices = 1000;
  return refine_round(m, crit);
}

}  // namespace

// The split criterion as adaptive_refine.h states it, bracketed 10% either side of each threshold:
// two corners disagreeing by more than k sqrt(s_i^2 + s_j^2) (k = 3) and, on edges no longer than
// relative_edge, by more than `relative` of their mean too (the larger threshold: a difference
// the noise cannot explain but under 10% is left alone there); an edge longer than coarse_edge
// always; none no longer than min_edge; triangles taken whole within max_vertices. The combined
// error replaced by the larger one (a threshold 41% lower) fails the first bracket, and the two
// thresholds' smaller taken (either rule splitting) the 10% one and the noise one.
TEST(Refine, TheSplitCriterionIsTheDocumentedOne) {
  RefineCriterion base;
  base.k = 3;
  base.min_edge = 0.1f;
  const double comb = std::sqrt(2.0) * 0.01;  // sigma 0.01 at both ends
  EXPECT_EQ(added_on_square(1 + 0.9 * 3 * comb, 0.01, base), 0u) << "within 3 combined standard errors";
  EXPECT_GT(added_on_square(1 + 1.1 * 3 * comb, 0.01, base), 0u) << "beyond 3 combined standard errors";
  RefineCriterion rel = base;
  rel.relative = 0.1, rel.relative_edge = 2.f;
  // |e0 - 1| = f (e0 + 1) / 2 at e0 = (2 + f) / (2 - f): 10% of the mean at f = 0.1.
  auto at = [](double f) { return (2 + f) / (2 - f); };
  EXPECT_EQ(added_on_square(at(0.09), 1e-6, rel), 0u) << "9% of the mean, far beyond the noise";
  EXPECT_GT(added_on_square(at(0.11), 1e-6, rel), 0u) << "11% of the mean, far beyond the noise";
  EXPECT_EQ(added_on_square(at(0.5), 0.2, rel), 0u) << "50% of the mean, within the noise";
  rel.relative_edge = 0.9f;  // every edge longer: the noise alone decides
  EXPECT_GT(added_on_square(at(0.05), 1e-6, rel), 0u) << "5% on edges past relative_edge";
  RefineCriterion coarse = base;
  coarse.coarse_edge = 1.1f;  // the diagonal only
  EXPECT_GT(added_on_square(1, 0.01, coarse), 0u) << "an edge longer than coarse_edge";
  coarse.coarse_edge = 1.5f;
  EXPECT_EQ(added_on_square(1, 0.01, coarse), 0u) << "no edge longer than coarse_edge";
  RefineCriterion fine = base;
  fine.min_edge = 1.5f;  // no edge is longer
  EXPECT_EQ(added_on_square(2, 0.01, fine), 0u) << "edges no longer than min_edge";
  // Both triangles picked: the first takes 3 new vertices, both 5 (the diagonal shared).
  for (const auto& [budget, added] : {std::pair<size_t, size_t>{6, 0}, {7, 3}, {8, 3}, {9, 5}}) {
    RefineCriterion b = base;
    b.max_vertices = budget;
    EXPECT_EQ(added_on_square(2, 0.01, b), added) << "a budget of " << budget << " vertices";
  }
}

TEST(Refine, BudgetAndNone) {
  auto dir = test::scratch_dir("refine-budget");
  const LoadResult lr = load_obj(coarse_scene(dir));
  Options none = refine_options();
  none.refine = Refine::None;
  const Solution kept = solve(lr.scene, none);
  EXPECT_EQ(kept.stats.refine_rounds, 0u);
  EXPECT_EQ(kept.mesh.size(), kept.stats.vertices);
  Options o = refine_options();
  o.max_vertices = kept.mesh.size() + 40;
  const Solution s = solve(lr.scene, o);
  EXPECT_GT(s.mesh.size(), kept.mesh.size());
  EXPECT_LE(s.mesh.size(), o.max_vertices);
}

TEST(Refine, TpdeClRefinesByDefault) {
  auto dir = test::scratch_dir("refine-cli");
  write_light_over_floor((dir / "lf.obj").string(), LightOverFloor{});
  const std::string base = std::string(TPDE_CLI) + " --device cpu --photons 20000 -q " + (dir / "lf.obj").string();
  ASSERT_EQ(std::system((base + " -o " + (dir / "a.ply").string() + " --stats " + (dir / "a.json").string()).c_str()),
            0);
  ASSERT_EQ(std::system((base + " --refine none -o " + (dir / "b.ply").string()).c_str()), 0);
  EXPECT_GT(read_ply((dir / "a.ply").string()).element("vertex")->count,
            read_ply((dir / "b.ply").string()).element("vertex")->count);
  EXPECT_NE(test::slurp(dir / "a.json").find("\"refine_rounds\""), std::string::npos);
  EXPECT_NE(std::system((base + " --refine sometimes -o " + (dir / "c.ply").string() + " 2>/dev/null").c_str()), 0);
}

namespace {

size_t repeated_faces(const SampleMesh& m) {
  std::set<std::array<uint32_t, 3>> seen;
  size_t repeats = 0;
  for (auto t : m.tris) {
    std::sort(t.begin(), t.end());
    repeats += !seen.insert(t).second;
  }
  return repeats;
}

}  // namespace

// A face that repeats another's corners (CornellBox-Original has two such quads) would be split
// alike in every round: the result mesh keeps one of each, counts them and says so.
TEST(Refine, RepeatedFacesAreKeptOnceAndNamed) {
  auto dir = test::scratch_dir("refine-repeats");
  write_light_over_floor((dir / "lf.obj").string(), LightOverFloor{});
  std::ifstream in(dir / "lf.obj");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // The first face line again, twice: two faces repeating one.
  const size_t f = text.find("\nf ");
  const std::string face = text.substr(f + 1, text.find('\n', f + 1) - f);
  test::write_file(dir / "lf.obj", text + face + face);
  Options o = refine_options();
  const Solution s = solve(load_obj((dir / "lf.obj").string()).scene, o);
  EXPECT_EQ(s.stats.duplicate_faces, 2u);
  EXPECT_EQ(repeated_faces(s.mesh), 0u);
  bool named = false;
  for (const auto& w : s.warnings)
    named = named || w.find("2 faces repeat another face's corners") != std::string::npos;
  EXPECT_TRUE(named);
}

TEST(Refine, CornellBoxOriginalRefinesWithoutRepeatedFaces) {
  const std::string obj = test::shared_dir() + "/scenes/cornell-box-original/CornellBox-Original.obj";
  TPDE_SKIP_WITHOUT_SHARED(obj);
  const Solution s = solve(load_obj(obj).scene, refine_options());
  EXPECT_GT(s.stats.duplicate_faces, 0u);
  EXPECT_EQ(repeated_faces(s.mesh), 0u);
}
