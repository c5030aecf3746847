// The disc radius per vertex (host/solve/vertex_radius.h): clips cut to a smaller radius are the
// probes at that radius, and merged with probes of the other vertices those of all; both back ends and the oracle agree
// on discs of different radii; the pilot gives a flat field the widest discs and a light's peak smaller ones, a curved
// surface discs a fraction of its radius of curvature; --radius and --radius-rule sphere keep one radius.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <tpde/load.h>
#include <tpde/solution.h>

#include "estimate_helper.h"
#include "solve/vertex_radius.h"
#include "sphere_furnace_mean.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

// A radius per vertex between 0.5 r and 1.5 r, from its index (no pattern the tiles could follow).
std::vector<float> mixed_radii(size_t n, float r) {
  std::vector<float> out(n);
  for (size_t v = 0; v < n; ++v) out[v] = r * (0.5f + float((v * 2654435761u) % 1000u) / 1000.f);
  return out;
}

// The six-mesh furnace box (crease-clipped discs at its edges and corners), loaded from `dir`;
// res: its faces' grid, the generator's default unless given.
LoadResult six_mesh_box(const char* dir_name, int res = 0) {
  auto dir = test::scratch_dir(dir_name);
  FurnaceBox fb;
  fb.six_meshes = true;
  if (res > 0) fb.res = res;
  write_furnace_box((dir / "box.obj").string(), fb);
  return load_obj((dir / "box.obj").string());
}

// Every other vertex of n two-sided.
std::vector<uint8_t> every_other_two_sided(size_t n) {
  std::vector<uint8_t> two_sided(n);
  for (size_t v = 0; v < n; ++v) two_sided[v] = v % 2;
  return two_sided;
}

}  // namespace

TEST(VertexRadius, ClipsCutToASmallerRadiusAreTheProbesAtThatRadius) {
  const LoadResult lr = six_mesh_box("vr-clamp");
  Tracer tracer(lr.scene);
  const SampleMesh m = build_sample_mesh(lr.scene);
  const std::vector<float> radii = mixed_radii(m.size(), 0.3f);
  const DiscClips wide = compute_disc_clips(tracer, m, 0.6f, 30.f);
  const DiscClips cut = clamp_clips(wide, radii);
  const DiscClips probed = compute_disc_clips(tracer, m, radii, 30.f);
  ASSERT_EQ(cut.front.clipped, probed.front.clipped);
  EXPECT_GT(cut.front.clipped, m.size() / 4);  // the box's edges and corners
  for (size_t v = 0; v < m.size(); ++v) {
    ASSERT_EQ(cut.front.offset[v] == TP_NO_CLIP, probed.front.offset[v] == TP_NO_CLIP) << v;
    // The probes start 1e-3 of the radius off the surface: the free radii agree to that.
    EXPECT_NEAR(cut.front.area[v], probed.front.area[v], 4e-3 * probed.front.area[v]) << v;
    EXPECT_EQ(cut.radius[v], radii[v]);
  }
}

TEST(VertexRadius, ProbesToTheirOwnRadiusWithTheWideHairAreTheWideProbesCut) {
  // What the solve does (choose_discs): each disc probed to its own radius from the wide discs'
  // start point (hair_radius) is, bit for bit, the disc probed to the wide radius and cut, front
  // and back, at a crease-clipped box whose every other vertex is two-sided.
  const LoadResult lr = six_mesh_box("vr-hair");
  Tracer tracer(lr.scene);
  const SampleMesh m = build_sample_mesh(lr.scene);
  const std::vector<uint8_t> two_sided = every_other_two_sided(m.size());
  const std::vector<float> radii = mixed_radii(m.size(), 0.3f);
  const DiscClips cut = clamp_clips(compute_disc_clips(tracer, m, 0.6f, 30.f, two_sided), radii);
  const DiscClips own = compute_disc_clips(tracer, m, radii, 30.f, two_sided, nullptr, 0.6f);
  ASSERT_EQ(own.radii, cut.radii);
  size_t clipped = 0;
  for (size_t v = 0; v < m.size(); ++v)
    for (auto [a, b] : {std::pair{&own.front, &cut.front}, std::pair{&own.back, &cut.back}}) {
      ASSERT_EQ(a->offset[v], b->offset[v]) << v;
      ASSERT_EQ(a->area[v], b->area[v]) << v;
      ASSERT_EQ(a->fit[v], b->fit[v]) << v;
      clipped += a->offset[v] != TP_NO_CLIP;
    }
  EXPECT_EQ(own.front.fitted + own.back.fitted, cut.front.fitted + cut.back.fitted);
  EXPECT_GT(clipped, m.size() / 4);  // the box's edges and corners
}

TEST(VertexRadius, RepresentativesCutAndTheRestProbedMergeToTheProbesOfAll) {
  // What the solve does since the representatives' wide discs are kept (choose_discs): every
  // third vertex's disc is its wide disc (probed to 0.6 at those vertices alone) cut to its
  // radius, the others are probed to their radii from the wide hair, and merge_clips puts them in
  // vertex order: bit for bit the discs of every vertex probed to its radius, front and back.
  const LoadResult lr = six_mesh_box("vr-merge");
  Tracer tracer(lr.scene);
  const SampleMesh m = build_sample_mesh(lr.scene);
  const std::vector<uint8_t> two_sided = every_other_two_sided(m.size());
  const std::vector<float> radii = mixed_radii(m.size(), 0.3f);
  std::vector<uint32_t> reps, rest;
  std::vector<uint8_t> reps_two_sided, rest_two_sided;
  std::vector<float> reps_r, rest_r;
  for (uint32_t v = 0; v < m.size(); ++v) {
    const bool rep = v % 3 == 0;
    (rep ? reps : rest).push_back(v);
    (rep ? reps_two_sided : rest_two_sided).push_back(two_sided[v]);
    (rep ? reps_r : rest_r).push_back(radii[v]);
  }
  const DiscClips wide =
      compute_disc_clips(tracer, m, std::vector<float>(reps.size(), 0.6f), 30.f, reps_two_sided, &reps);
  const DiscClips cut = clamp_clips(wide, reps_r);
  const DiscClips probed = compute_disc_clips(tracer, m, rest_r, 30.f, rest_two_sided, &rest, 0.6f);
  const DiscClips merged = merge_clips(m.size(), {{&cut, &reps}, {&probed, &rest}});
  const DiscClips all = compute_disc_clips(tracer, m, radii, 30.f, two_sided, nullptr, 0.6f);
  ASSERT_EQ(merged.radii, all.radii);
  ASSERT_EQ(merged.radius, all.radius);
  ASSERT_EQ(merged.two_sided, all.two_sided);
  for (auto [a, b] : {std::pair{&merged.front, &all.front}, std::pair{&merged.back, &all.back}}) {
    ASSERT_EQ(a->offset, b->offset);
    ASSERT_EQ(a->area, b->area);
    ASSERT_EQ(a->fit, b->fit);
    EXPECT_EQ(a->clipped, b->clipped);
    EXPECT_EQ(a->fitted, b->fitted);
  }
  EXPECT_GT(all.clipped(), m.size() / 4);                                  // the box's edges and corners
  EXPECT_THROW(merge_clips(m.size(), {{&cut, &reps}}), std::logic_error);  // the rest in no part
}

TEST(VertexRadius, TheSolvesDiscsAreEachDiscProbedToItsRadius) {
  // The solve end to end (choose_discs: the representatives' wide discs cut, the other discs
  // probed, merged): on a box meshed finer than the representatives' spacing, the free areas it
  // divides by are, bit for bit, those of every disc probed to its chosen radius from the wide
  // discs' hair, front and back (probing the others from their own hair fails it). The radii are
  // read from the solution, so a representative given another's radius would pass here: the
  // real-scene PLYs compared with cmp against the version that probed every disc pinned that.
  const LoadResult lr = six_mesh_box("vr-solve-discs", 40);
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.radius_rule = RadiusRule::Pilot;
  o.device = DeviceSpec::parse("cpu");
  o.photons = 20000;
  o.refine = Refine::None;
  const Solution sol = solve(lr.scene, o);
  const float r_max = radius_bounds(default_radius(lr.scene, o.photons)).r_max;
  ASSERT_GT(kPilotRepSpacing * r_max, 0.05f * 1.5f) << "the mesh (step 0.05) must be finer than the spacing";
  Tracer tracer(lr.scene);
  const DiscClips all =
      compute_disc_clips(tracer, sol.mesh, sol.disc_radius, float(o.crease_degrees), sol.two_sided, nullptr, r_max);
  ASSERT_EQ(sol.disc_area.size(), all.front.area.size());
  for (size_t v = 0; v < sol.mesh.size(); ++v) {
    ASSERT_EQ(sol.disc_area[v], all.front.area[v]) << v;
    if (sol.two_sided[v]) {
      ASSERT_EQ(sol.disc_area_back[v], all.back.area[v]) << v;
    }
  }
  EXPECT_GT(all.front.clipped, sol.mesh.size() / 10);  // the box's edges and corners
  EXPECT_LT(*std::min_element(sol.disc_radius.begin(), sol.disc_radius.end()),
            *std::max_element(sol.disc_radius.begin(), sol.disc_radius.end()));
}

TEST(VertexRadius, ClipsOfSomeVerticesAreThoseOfTheWholeMesh) {
  // clamp_clips on a subset (the pilot's representatives): the clips of vertex only[k] of the whole
  // mesh, bit for bit, front and back (whole outside the box), at a crease-clipped box whose every
  // other vertex is two-sided.
  const LoadResult lr = six_mesh_box("vr-subset");
  Tracer tracer(lr.scene);
  const SampleMesh m = build_sample_mesh(lr.scene);
  const std::vector<uint8_t> two_sided = every_other_two_sided(m.size());
  const DiscClips wide = compute_disc_clips(tracer, m, 0.6f, 30.f, two_sided);
  const std::vector<float> radii = mixed_radii(m.size(), 0.3f);
  std::vector<uint32_t> only;
  std::vector<float> sub_radii;
  for (uint32_t v = m.size() - 1; v < m.size(); v = v >= 3 ? v - 3 : uint32_t(m.size())) {
    only.push_back(v);  // every third vertex, in reverse order
    sub_radii.push_back(radii[v]);
  }
  const DiscClips all = clamp_clips(wide, radii), sub = clamp_clips(wide, sub_radii, &only);
  ASSERT_EQ(sub.radius.size(), only.size());
  size_t clipped = 0;
  for (size_t k = 0; k < only.size(); ++k) {
    const uint32_t v = only[k];
    ASSERT_EQ(sub.radius[k], all.radius[v]);
    ASSERT_EQ(sub.two_sided[k], all.two_sided[v]);
    for (auto [a, b] : {std::pair{&sub.front, &all.front}, std::pair{&sub.back, &all.back}}) {
      ASSERT_EQ(a->area[k], b->area[v]) << v;
      ASSERT_EQ(a->fit[k], b->fit[v]) << v;
      ASSERT_EQ(a->offset[k] == TP_NO_CLIP, b->offset[v] == TP_NO_CLIP) << v;
      if (a->offset[k] == TP_NO_CLIP) continue;
      ++clipped;
      for (int j = 0; j < TP_SECTORS; ++j) ASSERT_EQ(sub.radii[a->offset[k] + j], all.radii[b->offset[v] + j]) << v;
    }
  }
  EXPECT_GT(clipped, only.size() / 4);  // the box's edges and corners
}

TEST(VertexRadius, BackEndsAndOracleAgreeOnDiscsOfDifferentRadii) {
  const test::TracedSoup soup("vr-equiv", 40, 7, 20000, 3);
  const Scene& s = soup.scene();
  const Segments& segs = soup.segs;
  const SampleMesh m = build_sample_mesh(s);
  const float r = 0.05f * s.radius;
  const std::vector<float> radii = mixed_radii(m.size(), r);
  test::BackendRun run;
  run.radii = &radii;
  run.two_sided = true;
  auto cpu = make_cpu_estimator();
  const test::PerVertex a = test::run_backend(*cpu, s, m, segs, r, run);
  const bool pocl = pocl_available();
  if (!pocl && test::opencl_required()) ADD_FAILURE() << "TPDE_REQUIRE_OPENCL is set but PoCL is absent";
  test::PerVertex b;
  if (pocl) {
    auto cl = make_cl_estimator(DeviceSpec::parse("pocl"));
    b = test::run_backend(*cl, s, m, segs, r, run);
  }
  long hits = 0;
  for (size_t v = 0; v < m.size(); ++v) {
    if (pocl) {
      ASSERT_EQ(a.hits[v], b.hits[v]) << v;
      ASSERT_EQ(a.hits_back[v], b.hits_back[v]) << v;
      ASSERT_EQ(a.cand[v], b.cand[v]) << v;
    }
    for (bool back : {false, true}) {
      const oracle::VertexResult ref = test::oracle_at(m, v, segs, radii[v], 1e-3f * radii[v], 1e-6 * s.radius, back);
      const uint32_t got = back ? a.hits_back[v] : a.hits[v];
      ASSERT_LE(std::abs(int(got) - ref.hits), ref.ambiguous) << "vertex " << v << " radius " << radii[v];
    }
    hits += a.hits[v] + a.hits_back[v];
  }
  EXPECT_GT(hits, 1000);
}

TEST(VertexRadius, AFlatFieldGetsTheWidestDiscsAndALightsPeakSmallerOnes) {
  auto dir = test::scratch_dir("vr-pilot");
  FurnaceBox fb;
  fb.six_meshes = true;
  fb.res = 12;
  write_furnace_box((dir / "box.obj").string(), fb);
  LightOverFloor lf;
  lf.res = 24;
  write_light_over_floor((dir / "lf.obj").string(), lf);
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.radius_rule = RadiusRule::Pilot;
  o.device = DeviceSpec::parse("cpu");
  o.photons = 300000;
  o.refine = Refine::None;
  {
    // Irradiance is the same everywhere: nothing but noise to trade against, at any radius.
    LoadResult lr = load_obj((dir / "box.obj").string());
    const Solution sol = solve(lr.scene, o);
    const float r_max = radius_bounds(default_radius(lr.scene, o.photons)).r_max;
    const size_t widest = size_t(
        std::count_if(sol.disc_radius.begin(), sol.disc_radius.end(), [&](float r) { return r >= 0.999f * r_max; }));
    EXPECT_GT(widest, sol.mesh.size() * 8 / 10) << "of " << sol.mesh.size();
    EXPECT_NEAR(sol.stats.radius_max, r_max, 1e-6 * r_max);
  }
  {
    // Under the light's centre E curves fastest: the pilot shrinks the disc there.
    LoadResult lr = load_obj((dir / "lf.obj").string());
    const Solution sol = solve(lr.scene, o);
    const float r_max = radius_bounds(default_radius(lr.scene, o.photons)).r_max;
    size_t centre = 0;
    double best = 1e30;
    for (size_t v = 0; v < sol.mesh.size(); ++v) {
      const double x = sol.mesh.pos[v].x + lr.scene.offset[0], y = sol.mesh.pos[v].y + lr.scene.offset[1];
      const double z = sol.mesh.pos[v].z + lr.scene.offset[2];
      const double d = std::hypot(x, z) + std::fabs(y) * 10;  // on the floor, nearest the centre
      if (d < best) best = d, centre = v;
    }
    EXPECT_LT(sol.disc_radius[centre], 0.5f * r_max);
    EXPECT_LT(sol.stats.radius_min, sol.stats.radius_max);
  }
}

TEST(VertexRadius, ACurvedSurfaceKeepsItsDiscsAFractionOfItsRadiusOfCurvature) {
  // The inside of a unit sphere is lit uniformly, as the flat furnace is, but a tangent disc there
  // leaves the surface: its curvature bounds the discs (0.8 (k r)^2 of bias, vertex_radius.h).
  auto dir = test::scratch_dir("vr-sphere");
  write_sphere_furnace((dir / "sphere.obj").string(), SphereFurnace{});
  LoadResult lr = load_obj((dir / "sphere.obj").string());
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.radius_rule = RadiusRule::Pilot;
  o.device = DeviceSpec::parse("cpu");
  o.photons = 300000;
  o.refine = Refine::None;
  const Solution sol = solve(lr.scene, o);
  const float r_max = radius_bounds(default_radius(lr.scene, o.photons)).r_max;
  EXPECT_LT(sol.stats.radius, 0.5 * r_max);
  EXPECT_LT(sol.stats.radius, 0.3);  // the sphere's radius of curvature is 1
  // And the answer is what discs of those radii measure on the sphere (about -0.9% at radii near
  // 0.1), within 5 standard errors of the photon count plus the facets' allowance.
  const test::SphereMean m = test::sphere_furnace_mean(sol, o.photons);
  std::printf("sphere at the pilot's radii: mean E %+.4f of exact, expected %+.4f, sigma %.4f\n", m.got - 1,
              m.expected - 1, m.sigma);
  EXPECT_NEAR(m.got, m.expected, 5 * m.sigma + test::kSphereFacetAllowance);
}

TEST(VertexRadius, FixedRadiusAndTheSphereRuleKeepOneRadius) {
  auto dir = test::scratch_dir("vr-fixed");
  LightOverFloor lf;
  write_light_over_floor((dir / "lf.obj").string(), lf);
  LoadResult lr = load_obj((dir / "lf.obj").string());
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.radius_rule = RadiusRule::Pilot;
  o.device = DeviceSpec::parse("cpu");
  o.photons = 20000;
  o.refine = Refine::None;
  o.radius_rule = RadiusRule::Sphere;
  const Solution sphere = solve(lr.scene, o);
  o.radius_rule = RadiusRule::Pilot;
  o.radius = 0.07;
  const Solution fixed = solve(lr.scene, o);
  for (size_t v = 0; v < sphere.mesh.size(); ++v) {
    EXPECT_EQ(sphere.disc_radius[v], default_radius(lr.scene, o.photons));
    EXPECT_EQ(fixed.disc_radius[v], 0.07f);
  }
}
