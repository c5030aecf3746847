// The pilot's representatives (host/solve/pilot_reps.h): every vertex lies within the spacing of
// its own on the same surface and the greedy choice leaves no two compatible representatives that
// close; a mesh coarser than the spacing keeps every vertex (so the pilot's radii are those with
// no representatives); on a mesh much finer than the wide disc the radii, and the error they give
// against Lambert's exact answer, are those of the full pilot; the hash grid's choice is a plain
// search's over every representative so far.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <random>

#include <tpde/load.h>

#include "common/vec.h"
#include "estimate_helper.h"
#include "solve/pilot_reps.h"
#include "solve/vertex_radius.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

const float kCosTilt = float(std::cos(kRepMaxTiltDegrees * M_PI / 180.0));

bool compatible(const SampleMesh& m, uint32_t a, uint32_t b) {
  return m.mesh[a] == m.mesh[b] && dot(m.nrm[a], m.nrm[b]) >= kCosTilt;
}

// The pilot's radii on `m` (the run's first 65,536 photons of `photons`), with representatives
// `spacing` r_max apart (0: every vertex).
std::vector<float> radii_of(const Scene& s, const SampleMesh& m, const Segments& pilot, uint64_t photons,
                            float spacing) {
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.radius_rule = RadiusRule::Pilot;
  const RadiusBounds b = radius_bounds(default_radius(s, photons));
  return pilot_radii(s, m, pilot, 65536, photons, b, o, 3, whole_discs(m, b.r_max), spacing);
}

}  // namespace

TEST(PilotReps, EveryVertexIsNearItsRepresentativeOnItsOwnSurface) {
  auto dir = test::scratch_dir("reps-near");
  FurnaceBox fb;
  fb.six_meshes = true;
  fb.res = 40;
  write_furnace_box((dir / "box.obj").string(), fb);
  const LoadResult lr = load_obj((dir / "box.obj").string());
  const SampleMesh m = build_sample_mesh(lr.scene);
  const float spacing = 0.12f;  // 2.4 grid steps of 0.05
  const PilotReps p = choose_pilot_reps(m, spacing, kCosTilt);
  ASSERT_EQ(p.of.size(), m.size());
  EXPECT_LT(p.ids.size(), m.size() / 3);
  EXPECT_GT(p.ids.size(), m.size() / 20);
  for (size_t k = 0; k < p.ids.size(); ++k) {
    ASSERT_EQ(p.of[p.ids[k]], k);  // a representative stands for itself
    if (k > 0) {
      ASSERT_LT(p.ids[k - 1], p.ids[k]);  // in vertex order
    }
  }
  for (size_t v = 0; v < m.size(); ++v) {
    const uint32_t j = p.ids[p.of[v]];
    ASSERT_TRUE(compatible(m, uint32_t(v), j)) << v;  // the box's faces are six meshes, its corners creases
    ASSERT_LT(length(m.pos[v] - m.pos[j]), spacing) << v;
  }
  // Greedy: a representative had no compatible one within the spacing before it.
  for (size_t a = 0; a < p.ids.size(); ++a)
    for (size_t b = 0; b < a; ++b)
      ASSERT_FALSE(compatible(m, p.ids[a], p.ids[b]) && length(m.pos[p.ids[a]] - m.pos[p.ids[b]]) < spacing)
          << p.ids[a] << " " << p.ids[b];
  // No spacing, or one below the mesh's step: every vertex its own.
  for (float s : {0.f, 0.04f}) {
    const PilotReps all = choose_pilot_reps(m, s, kCosTilt);
    ASSERT_EQ(all.ids.size(), m.size()) << s;
    for (size_t v = 0; v < m.size(); ++v) ASSERT_EQ(all.of[v], v);
  }
}

// The greedy choice against the rule searched plainly (every representative so far, no grid):
// eight scene meshes over one another, normals a few degrees apart, positions on both sides of
// the origin and on cell boundaries (multiples of the spacing), repeated positions.
TEST(PilotReps, TheGridChoosesWhatAPlainSearchChooses) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> at(-1.f, 1.f), tilt(-0.05f, 0.05f);
  const float spacing = 0.125f;
  SampleMesh m;
  for (int i = 0; i < 6000; ++i) {
    float3 p{at(rng), at(rng), 0.1f * at(rng)};
    if (i % 7 == 0) p.x = spacing * float(int(8 * p.x));  // on a cell boundary
    if (i % 11 == 0 && i > 0) p = m.pos[size_t(i / 2)];   // a repeated position
    m.pos.push_back(p);
    m.nrm.push_back(normalize(float3{tilt(rng), tilt(rng), 1.f}));
    m.mesh.push_back(uint32_t(rng() % 8));
  }
  const PilotReps got = choose_pilot_reps(m, spacing, kCosTilt);
  PilotReps want;
  for (uint32_t v = 0; v < m.size(); ++v) {
    uint32_t best = UINT32_MAX;
    float best_d2 = spacing * spacing;
    for (uint32_t k = 0; k < want.ids.size(); ++k) {
      const uint32_t j = want.ids[k];
      if (!compatible(m, j, v)) continue;
      const float3 d = m.pos[j] - m.pos[v];
      if (dot(d, d) < best_d2) best = k, best_d2 = dot(d, d);  // ties: the first, the least k
    }
    if (best == UINT32_MAX) best = uint32_t(want.ids.size()), want.ids.push_back(v);
    want.of.push_back(best);
  }
  EXPECT_GT(want.ids.size(), 600u);
  EXPECT_LT(want.ids.size(), 5000u);
  EXPECT_EQ(got.ids, want.ids);
  EXPECT_EQ(got.of, want.of);
}

TEST(PilotReps, ACoarseMeshKeepsThePilotOnEveryVertex) {
  auto dir = test::scratch_dir("reps-coarse");
  LightOverFloor lf;
  lf.res = 24;  // steps of 0.083; the wide disc at 1 M photons is ~0.2, its quarter 0.05
  write_light_over_floor((dir / "lf.obj").string(), lf);
  const LoadResult lr = load_obj((dir / "lf.obj").string());
  const SampleMesh m = build_sample_mesh(lr.scene);
  Tracer tracer(lr.scene);
  const Segments pilot = test::trace_photons(tracer, 65536, 5);
  const uint64_t photons = 1000000;
  const float rw = radius_bounds(default_radius(lr.scene, photons)).r_max;
  ASSERT_EQ(choose_pilot_reps(m, kPilotRepSpacing * rw, kCosTilt).ids.size(), m.size());
  const std::vector<float> reps = radii_of(lr.scene, m, pilot, photons, kPilotRepSpacing);
  const std::vector<float> all = radii_of(lr.scene, m, pilot, photons, 0.f);
  EXPECT_LT(*std::min_element(all.begin(), all.end()), 0.9f * rw);  // the light's peak: not all r_max
  for (size_t v = 0; v < m.size(); ++v) ASSERT_EQ(reps[v], all[v]) << v;
}

namespace {

// On a fine mesh: the radii with and without representatives, and the RMS error of the
// irradiance on each set of (crease-clipped) discs from the same photons against Lambert's exact
// answer at the vertices `ref` gives one for.
void expect_fine_mesh_matches_full_pilot(const std::string& obj, double light_power,
                                         const std::function<std::optional<double>(P3, P3)>& ref) {
  const LoadResult lr = load_obj(obj);
  const Scene& s = lr.scene;
  const SampleMesh m = build_sample_mesh(s);
  Tracer tracer(s);
  const uint64_t photons = 200000;
  const Segments pilot = test::trace_photons(tracer, 65536, 5);
  const RadiusBounds b = radius_bounds(default_radius(s, photons));
  const DiscClips wide = compute_disc_clips(tracer, m, b.r_max, 30.f);
  const size_t nreps = choose_pilot_reps(m, kPilotRepSpacing * b.r_max).ids.size();
  EXPECT_LT(nreps, m.size() / 4);
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.radius_rule = RadiusRule::Pilot;
  const std::vector<float> reps = pilot_radii(s, m, pilot, 65536, photons, b, o, 3, wide, kPilotRepSpacing);
  const std::vector<float> all = pilot_radii(s, m, pilot, 65536, photons, b, o, 3, wide, 0.f);
  const Segments segs = test::trace_photons(tracer, photons, 9);  // each photon: 1 / photons of the power
  auto cpu = make_cpu_estimator();
  auto rms_error = [&](const std::vector<float>& radii) {
    const DiscClips clips = clamp_clips(wide, radii);
    test::BackendRun run;
    run.clips = &clips;
    run.flags = TP_BOUNDARY_FIX;
    const test::PerVertex pv = test::run_backend(*cpu, s, m, segs, b.r_max, run);
    double se = 0, ref2 = 0;
    for (size_t v = 0; v < m.size(); ++v) {
      const P3 x{m.pos[v].x + s.offset[0], m.pos[v].y + s.offset[1], m.pos[v].z + s.offset[2]};
      const auto e_ref = ref(x, {m.nrm[v].x, m.nrm[v].y, m.nrm[v].z});
      if (!e_ref) continue;
      const double e = pv.sum[v][0] * light_power / double(clips.front.area[v]);
      se += (e - *e_ref) * (e - *e_ref), ref2 += *e_ref * *e_ref;
    }
    return std::sqrt(se / ref2);
  };
  double log_ratio = 0;
  for (size_t v = 0; v < m.size(); ++v) log_ratio += std::fabs(std::log(reps[v] / all[v]));
  const double e_reps = rms_error(reps), e_all = rms_error(all);
  std::printf(
      "r_max %.3f, %zu vertices, %zu representatives: radii %.1f%% apart (mean |log ratio|), RMS error %.2f%% "
      "against %.2f%% with the pilot on every vertex\n",
      b.r_max, m.size(), nreps, 100 * log_ratio / double(m.size()), 100 * e_reps, 100 * e_all);
  // A vertex's noise is interpolated from the representatives around it and its ring test pooled
  // over them; their wide discs share at least 84% of their neighbours': the radii differ by the
  // pilot noise of the rest (measured 1.6% and 4.5%; copying its own representative's noise,
  // 5.6% and 9.0%, drew representative-sized patches on a finely meshed floor).
  EXPECT_LT(log_ratio / double(m.size()), 0.07);
  // Near its optimum the squared error grows by 4 d^2 for radii d off in log (vertex_radius.h's
  // v / x + B^2 x^2, x = (r / r_max)^2): radii 7% off cost 1% of RMS error; 5% leaves room for
  // the noise both estimates share.
  EXPECT_LT(e_reps, 1.05 * e_all) << "all " << e_all;
}

}  // namespace

TEST(PilotReps, AFineMeshGetsTheFullPilotsRadiiAndError) {
  auto dir = test::scratch_dir("reps-fine");
  {
    LightOverFloor lf;
    lf.res = 80;  // steps of 0.025: the wide disc's quarter (0.09 at 200k photons) spans several
    write_light_over_floor((dir / "lf.obj").string(), lf);
    const std::vector<P3> light = light_over_floor_polygon(lf);
    expect_fine_mesh_matches_full_pilot(
        (dir / "lf.obj").string(), M_PI * lf.radiance * lf.light_size * lf.light_size,
        [&](P3 x, P3) -> std::optional<double> {
          if (std::fabs(x[1]) > 1e-6 || std::max(std::fabs(x[0]), std::fabs(x[2])) > 0.8)
            return std::nullopt;  // the floor, off its rim
          return lambert_irradiance(light, x, {0, 1, 0}, lf.radiance);
        });
  }
  {
    // A floor and a wall at a crease, where the wide discs are clipped.
    LightBesideWall lw;
    lw.res = 80;
    write_light_beside_wall((dir / "lw.obj").string(), lw);
    const std::vector<P3> light = light_beside_wall_polygon(lw);
    expect_fine_mesh_matches_full_pilot((dir / "lw.obj").string(), M_PI * lw.radiance * lw.light_size * lw.light_size,
                                        [&](P3 x, P3 n) -> std::optional<double> {
                                          // A disc's width off the crease (x = -1, y = 0) and the rims.
                                          const bool floor = x[1] < 1e-6, off = floor ? x[0] > -0.6 : x[1] > 0.4;
                                          if (!off || std::fabs(x[2]) > 0.6 || x[0] > 0.6 || x[1] > 0.6)
                                            return std::nullopt;
                                          // Within a disc of the light's plane the wall's light falls
                                          // to 0 at grazing, while the boundary correction scales the
                                          // reachable side as if uniform: biased for any radius rule,
                                          // it compares how much of the bias each rule's radii take.
                                          if (x[1] > lw.height - 0.4) return std::nullopt;  // r_max 0.373
                                          return lambert_irradiance(light, x, n, lw.radiance);
                                        });
  }
}

// The pilot's fallback: a vertex whose wide disc the pilot crosses fewer than 64 times keeps the
// scene-wide rule's radius, one it never crosses the widest, and any other the optimum within
// [r_min, r_max]. A light over a black floor (every vertex its own representative: spacing 0),
// 3,000 pilot photons on discs of r_max = 0.12, so that the crossings run from a few at the
// floor's corners to hundreds under the light; r_rule set outside [r_min, r_max] so that no
// optimum can equal it. Each vertex's count comes from the brute-force oracle, not the pilot;
// vertices within the oracle's ties of 64 (or of 0) are left out.
TEST(PilotReps, FewerThan64PilotCrossingsKeepTheSceneWideRadius) {
  auto dir = test::scratch_dir("reps-fallback");
  LightOverFloor lf;
  lf.res = 16;
  write_light_over_floor((dir / "lf.obj").string(), lf);
  const LoadResult lr = load_obj((dir / "lf.obj").string());
  const SampleMesh m = build_sample_mesh(lr.scene);
  Tracer tracer(lr.scene);
  const uint64_t pilot_photons = 3000, photons = 100000000;
  const Segments pilot = test::trace_photons(tracer, pilot_photons, 5);
  const RadiusBounds b{0.03f, 0.12f, 0.011f};
  Options o;
  o.direct = Direct::Photons;
  o.radius_rule = RadiusRule::Pilot;
  const std::vector<float> r =
      pilot_radii(lr.scene, m, pilot, pilot_photons, photons, b, o, 3, whole_discs(m, b.r_max), 0.f);
  const float eps = plane_tolerance(b.r_max);
  int few = 0, many = 0;
  for (size_t v = 0; v < m.size(); ++v) {
    if (m.nrm[v].y < 0.99f) continue;  // the light's vertices face down, unlit
    const oracle::VertexResult k = test::oracle_at(m, v, pilot, b.r_max, eps, 1e-6 * lr.scene.radius);
    if (k.hits + k.ambiguous >= 64 && k.hits - k.ambiguous < 64) continue;
    if (k.hits - k.ambiguous <= 0 && k.hits + k.ambiguous > 0) continue;
    if (k.hits == 0) {
      EXPECT_EQ(r[v], b.r_max) << "vertex " << v << ": no crossing, the widest disc";
    } else if (k.hits < 64) {
      ++few;
      EXPECT_EQ(r[v], b.r_rule) << "vertex " << v << ": " << k.hits << " crossings";
    } else {
      ++many;
      EXPECT_GE(r[v], b.r_min) << "vertex " << v << ": " << k.hits << " crossings";
      EXPECT_LE(r[v], b.r_max) << "vertex " << v << ": " << k.hits << " crossings";
    }
  }
  std::printf("%d floor vertices under 64 crossings, %d over\n", few, many);
  EXPECT_GT(few, 20);
  EXPECT_GT(many, 20);
}
