// The solve as a sequence of named stages: check the options, choose the radius and tolerance,
// build the sample mesh, set up the tracer, trace a pilot (segments per photon; the meshes photons
// reach from behind), set up the estimator (device, disc clips of both sides, frames and tiles),
// plan the passes within the memory, run them (trace, then estimate; in rounds until an error or a
// time is reached, solve/rounds.h), refine the mesh where the light changes (--refine auto: new
// vertices estimated from the same photons), release what the passes held, and turn the sums into
// irradiance and radiosity. Shared by ranks (tpde/ranks.h), each rank runs its passes and rank 0
// adds their sums in pass order (solve/rank_split.h), then refines alone.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include <tpde/load.h>
#include <tpde/solution.h>

#include "common/counts.h"
#include "common/progress.h"
#include "common/vec.h"
#include "estimate/disc_estimator.h"
#include "estimate/moment_fit.h"
#include "estimate/photon_map.h"
#include "scene/adaptive_refine.h"
#include "scene/texture.h"
#include "solve/memory_plan.h"
#include "solve/rank_split.h"
#include "solve/rounds.h"
#include "solve/vertex_radius.h"
#include "trace/tracer.h"

namespace tpde {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

bool grey(const std::array<float, 3>& c) { return c[0] == c[1] && c[0] == c[2]; }

// A scene whose every reflectance, texture, transmission and emission (the sky and sun's
// included) is grey carries one power channel: its photons' three channels stay equal through
// every bounce (survival, reflection and transmission scale them alike).
bool all_grey(const Scene& s, const Options& o) {
  for (const Material& m : s.materials) {
    if (!grey(m.kd) || !grey(m.ke) || !grey(m.transmit)) return false;
    if (m.kd_map >= 0 && !s.textures[size_t(m.kd_map)].grey) return false;
  }
  return grey(o.sky) && (!o.sun || grey(o.sun->irradiance));
}

// Stage: something must emit; InputError names the scene file, as the loader would.
void check_lights(const Scene& scene, const Options& o) {
  const DistantLights d = distant_lights(o);
  if (d.any()) return;
  for (uint32_t i = 0; i < scene.triangles.size(); ++i)
    if (scene.materials[scene.triangles[i].material].emits() && scene.area(i) > 0.f) return;
  throw InputError(scene.path, 0, "no emitter: no face has a material with Ke > 0 and non-zero area, and there is no sky or sun");
}

std::string pass_label(const char* phase, uint64_t round, bool rounds, uint64_t pass, uint64_t passes) {
  std::string s = phase;
  if (rounds) s += " round " + std::to_string(round + 1);
  if (passes > 1) s += " " + std::to_string(pass + 1) + "/" + std::to_string(passes);
  return s;
}

// Whether each vertex's radius comes from the pilot (vertex_radius.h).
bool pilot_rule(const Options& o) { return o.radius <= 0 && o.radius_rule == RadiusRule::Pilot; }

// The scene-wide radius: --radius, or the bounding-sphere rule (the pilot's radii lie around it).
float scene_radius_rule(const Scene& scene, const Options& o) {
  return o.radius > 0 ? float(o.radius) : default_radius(scene, o.photons);
}

// The largest disc radius of the solve (the distant lights' start discs reach past it).
float largest_radius(const Scene& scene, const Options& o) {
  const float r0 = scene_radius_rule(scene, o);
  return pilot_rule(o) ? radius_bounds(r0).r_max : r0;
}

// Stage: the scene-wide radius (the pilot may choose a radius per vertex around it), the plane
// tolerance (kernels/disc_math.h; its disc term, the vertex's own coordinates add theirs), the
// channels and the corrections, as the statistics report them.
void choose_disc(const Scene& scene, const Options& o, Stats& st) {
  const float r = scene_radius_rule(scene, o);
  st.radius = st.radius_min = st.radius_max = r;
  st.eps = plane_tolerance(r);
  st.channels = o.grey_one_channel && all_grey(scene, o) ? 1 : 3;
  st.bytes_per_segment = sizeof(Segment);
  const bool pm = o.estimator == EstimatorKind::PhotonMap;
  for (const char* name : {o.concave_fix ? "concave" : "", o.boundary_fix ? "boundary" : "", o.crease_fix ? "crease" : ""})
    if (*name && !pm) st.corrections += (st.corrections.empty() ? "" : ",") + std::string(name);
  if (st.corrections.empty()) st.corrections = "none";
}

// Stage: the sample points (the mesh vertices, refined to --max-edge, within what the memory holds).
SampleMesh sample_points(const Scene& scene, const Options& o, Stats& st) {
  SampleMesh m = build_sample_mesh(scene, float(o.crease_degrees));
  if (o.max_edge > 0) refine_max_edge(m, float(o.max_edge), max_sample_vertices(o));
  st.vertices = m.size();
  st.triangles = m.tris.size();
  return m;
}

constexpr uint64_t kPilotPhotons = 65536;

// What the first photons of the run tell before it starts.
struct Pilot {
  Segments segs;                   // their segments (the memory plan buckets them)
  uint64_t photons = 0;
  double segments_per_photon = 0;
  std::vector<uint8_t> two_sided;  // per sample vertex: its mesh is hit from behind
  std::vector<uint8_t> mesh_two_sided;  // the same per scene mesh (for vertices added later)
};

// Stage: the pilot, photons [0, min(N, kPilotPhotons)) of the run itself (the same whatever the
// passes, so the back sides chosen do not depend on them; in rounds, N is the photons there may
// be: every round's photons follow the first's). A mesh no pilot photon hits from behind
// gets no back-side estimate: in a consistently wound room that is every wall, whose back faces
// the outside.
Pilot trace_pilot(const Tracer& tracer, const SampleMesh& mesh, const Options& o, Stats& st) {
  Pilot p;
  p.two_sided.assign(mesh.size(), 0);
  p.mesh_two_sided.assign(tracer.scene().meshes.size(), 0);
  TraceConfig pc;
  pc.seed = o.seed;
  pc.count = p.photons = std::min<uint64_t>(in_rounds(o) ? kPilotPhotons : o.photons, kPilotPhotons);
  pc.total_photons = power_unit(o.photons);
  pc.max_bounces = o.max_bounces;
  pc.sobol = o.sampler == Sampler::Sobol;
  pc.count_back_hits = !o.one_sided;
  const TraceStats ts = tracer.trace(pc, p.segs);
  p.segments_per_photon = double(ts.segments) / double(pc.count);
  if (o.one_sided) return p;
  for (size_t k = 0; k < ts.back_hits.size(); ++k) {
    p.mesh_two_sided[k] = ts.back_hits[k] > 0;
    st.two_sided_meshes += p.mesh_two_sided[k];
  }
  for (size_t v = 0; v < mesh.size(); ++v) {
    p.two_sided[v] = ts.back_hits[mesh.mesh[v]] > 0;
    st.two_sided_vertices += p.two_sided[v];
  }
  return p;
}

// Stage: each vertex's radius and its discs' free regions (the crease correction's probes, or
// whole discs): --radius or the sphere rule everywhere, or from the pilot (vertex_radius.h; on
// the CPU, the same for every device and rank), on discs probed once to the largest radius and
// cut to each vertex's.
DiscClips choose_discs(const SampleMesh& mesh, const Tracer& tracer, const Options& o, const Pilot& pilot, Stats& st) {
  const Scene& scene = tracer.scene();
  const float r0 = scene_radius_rule(scene, o);
  const float r_probe = largest_radius(scene, o);
  auto t0 = Clock::now();
  DiscClips clips = o.crease_fix && o.estimator == EstimatorKind::Tpde
                        ? compute_disc_clips(tracer, mesh, r_probe, float(o.crease_degrees), pilot.two_sided)
                        : whole_discs(mesh, r_probe, pilot.two_sided);
  st.clip_seconds = since(t0);
  if (!pilot_rule(o)) return clips;
  t0 = Clock::now();
  std::vector<float> r = pilot_radii(scene, mesh, pilot.segs, pilot.photons, o.photons, radius_bounds(r0), o,
                                     st.channels, clips);
  clips = clamp_clips(clips, r);
  st.radius_seconds = since(t0);
  st.radius = median_radius(r);
  st.eps = plane_tolerance(float(st.radius));
  if (!r.empty()) {
    st.radius_min = *std::min_element(r.begin(), r.end());
    st.radius_max = *std::max_element(r.begin(), r.end());
  }
  return clips;
}

// The estimator of a solve and what it runs on.
struct EstimatorSetup {
  std::unique_ptr<Estimator> backend;  // tpde only
  std::unique_ptr<PassEstimator> pass;
  const DiscEstimator* disc = nullptr;  // tpde: pass, as what it is (the memory plan reads its frames)
};

// Stage: the device and the estimator (for tpde: the disc clips, found with the tracer, the
// frames and the tiles, sized for the run's segments in one pass).
EstimatorSetup make_pass_estimator(const Scene& scene, const SampleMesh& mesh, const Tracer& tracer, const Options& o,
                                   const Pilot& pilot, Stats& st) {
  EstimatorSetup e;
  DiscClips clips = choose_discs(mesh, tracer, o, pilot, st);
  const float r = float(st.radius);  // the median: sizes the bucket cells
  if (o.estimator == EstimatorKind::PhotonMap) {
    e.pass = std::make_unique<PhotonMapEstimator>(mesh, std::move(clips.radius), pilot.two_sided);
    return e;
  }
  e.backend = make_estimator(o.device, o.memory);
  st.clipped_vertices = clips.clipped();
  // The frames' cells are sized for a pass's segments: at least as many passes as the segment
  // records alone need (the plan, made with these frames, may add more).
  const uint64_t passes = least_passes(o, pilot.segments_per_photon);
  const double rays = std::min(1e15, pilot.segments_per_photon * double(ceil_div(o.photons, passes)));
  auto disc = std::make_unique<DiscEstimator>(*e.backend, mesh, std::move(clips), scene.face_normals(),
                                              disc_setup(o, r, scene.radius, st.channels, size_t(rays)));
  e.disc = disc.get();
  e.pass = std::move(disc);
  return e;
}

// Stage: the number of passes (--passes, raised when one pass would not fit --memory or, without
// it, 1 GiB or the machine; what cannot fit is refused before any work).
MemoryPlan plan_passes(const EstimatorSetup& est, const Pilot& pilot, const Options& o, const SampleMesh& mesh,
                       Stats& st, const Logger& log) {
  PlanInputs in;
  in.vertices = mesh.size();
  in.triangles = mesh.tris.size();
  in.pilot = &pilot.segs;
  in.pilot_photons = pilot.photons;
  if (est.disc) {
    in.disc = est.disc;
    in.opencl = est.backend->name() != "cpu";
  }
  const MemoryPlan plan = plan_memory(o, in);
  st.memory_passes = plan.passes;
  if (log && plan.passes != o.passes) {
    char b[32];
    std::snprintf(b, sizeof b, "%.0f MB", double(plan.budget) / 1e6);
    log(std::to_string(plan.passes) + " passes to stay within " + (o.memory ? "--memory " : "") + b);
  }
  return plan;
}

// Stage: one pass's photons into `segs`: pass p of K of round k traces photons
// k N + pass_photons(N, p, K) (common/counts.h), N = o.photons; every photon carries power in units
// of 1 / power_unit(N), a power of two, so that a run's photon powers differ from another's only
// by a power of two and sums of the same photons agree bit for bit after scaling.
TraceStats trace_pass(const Tracer& tracer, const Options& o, uint64_t round, uint64_t pass, uint64_t passes,
                      Segments& segs) {
  const PhotonRange range = pass_photons(o.photons, pass, passes);
  TraceConfig tc;
  tc.seed = o.seed;
  tc.first_photon = round * o.photons + range.first;
  tc.count = range.count;
  tc.total_photons = power_unit(o.photons);
  tc.max_bounces = o.max_bounces;
  tc.sobol = o.sampler == Sampler::Sobol;
  segs.clear();
  Progress prog(pass_label("tracing", round, in_rounds(o), pass, passes), tc.count, o.progress, "photons");
  return tracer.trace(tc, segs, &prog);
}

// Stage: one round's passes (a run without --target-error or --time-limit is one round), traced
// then estimated; the sums add up over the passes and the rounds. Shared by ranks, this rank runs
// its own passes and keeps each one's sums apart; after each slot of K passes rank 0 adds them in
// pass order (solve/rank_split.h).
void run_passes(const Tracer& tracer, PassEstimator& est, const Options& o, uint64_t passes, uint64_t round,
                VertexSums& sums, Segments& segs, PassCounters& pc, Solution& sol, RankSplit& split,
                const Logger& log) {
  Stats& st = sol.stats;
  for (uint64_t pass = 0; pass < passes; ++pass) {
    if (!split.runs(pass)) {
      if (split.closes_slot(pass, passes)) split.merge_slot(sums, st, pc);
      continue;
    }
    const auto t0 = Clock::now();
    const TraceStats ts = trace_pass(tracer, o, round, pass, passes, segs);
    st.trace_seconds += since(t0);
    st.photons += ts.photons, st.segments += ts.segments;
    st.capped_photons += ts.capped, st.escaped_segments += ts.escaped;
    st.local_segments += ts.local_segments, st.local_escaped_segments += ts.local_escaped;
    st.distant_photons += ts.distant_photons, st.distant_missed_photons += ts.distant_missed;
    st.second_hits_skipped += ts.convex_first_hits;
    if (round == 0 && pass == 0 && ts.local_photons > 0 && ts.lost == ts.local_photons)
      sol.warnings.push_back("every photon left the scene on its first segment: do the emitters face away from all "
                             "geometry? (Ke is emitted along the counter-clockwise normal)");
    const std::string label = pass_label("estimating", round, in_rounds(o), pass, passes);
    if (split.shared()) {
      VertexSums own(sums.size());
      est.add_pass(segs, own, pc, label, o.progress);
      split.keep(pass, std::move(own));
    } else {
      est.add_pass(segs, sums, pc, label, o.progress);
    }
    if (split.closes_slot(pass, passes)) split.merge_slot(sums, st, pc);
    if (log && passes > 1)
      log("pass " + std::to_string(pass + 1) + "/" + std::to_string(passes) + ": " + std::to_string(ts.segments) +
          " segments");
  }
  st.passes += passes;
}

// Stage: the counters of all passes, into the statistics.
void count_passes(const PassCounters& pc, const VertexSums& sums, Stats& st) {
  st.build_seconds += pc.build_seconds();
  st.bucket_seconds = pc.bucket_seconds;
  st.pair_seconds = pc.pair_seconds;
  st.estimate_seconds += pc.estimate_seconds;
  st.binned_rays = pc.binned_rays;
  st.dropped_copies = pc.dropped_copies;
  st.bucket_bytes = pc.bucket_bytes;
  st.patches_per_face = pc.patches_per_face;
  st.slabs = pc.slabs;
  for (size_t v = 0; v < sums.size(); ++v) {
    st.hits += sums.hits[v] + sums.hits_back[v];
    st.back_hits += sums.hits_back[v];
    st.candidates += sums.cand[v];
    st.boundary_corrected += sums.corrected[v];
  }
}

// Stage: a leak is light of the scene's own emitters leaving a scene that looks closed from its
// centre (a gap, an emitter poking through a wall). Distant lights are left out: their photons
// start outside the scene, and light reflected off its outside leaves it as it should.
void check_leak(const Tracer& tracer, Solution& sol) {
  Stats& st = sol.stats;
  st.open_fraction = tracer.open_fraction();
  if (st.local_segments == 0 || st.open_fraction > 0.01) return;
  const double leak = double(st.local_escaped_segments) / double(st.local_segments);
  if (leak <= 0.03) return;
  char line[256];
  std::snprintf(line, sizeof line,
                "%.1f%% of the photon segments from the scene's emitters leave it, although it looks closed from its "
                "centre: a leak (a gap between surfaces, or an emitter poking through a wall?)",
                100.0 * leak);
  sol.warnings.push_back(line);
}

// Per sample vertex, what turns its sums into irradiance: the area each side's sum is divided by,
// and the local-linear fit's rows of clipped sides (moment_fit.h; {0, 0, 0}: the plain estimate).
struct DiscSides {
  std::vector<float> radius, area, area_back;
  std::vector<std::array<double, 3>> fit, fit_back;  // empty without the fit
  // Appends the sides of an estimator's vertices.
  void append(const PassEstimator& e, bool moment_fit) {
    radius.insert(radius.end(), e.disc_radius().begin(), e.disc_radius().end());
    area.insert(area.end(), e.disc_area().begin(), e.disc_area().end());
    area_back.insert(area_back.end(), e.disc_area_back().begin(), e.disc_area_back().end());
    if (!moment_fit || !e.fit_rows(false)) return;
    fit.insert(fit.end(), e.fit_rows(false)->begin(), e.fit_rows(false)->end());
    fit_back.insert(fit_back.end(), e.fit_rows(true)->begin(), e.fit_rows(true)->end());
  }
};

// E at a side from its sums: the fit's a where the side has a fit row (clamped at 0: with few
// crossings the fitted plane can dip below zero at the vertex), else sum / area.
double side_irradiance(double sum, double mu, double mv, const std::array<double, 3>* row, double power, float area,
                       float r) {
  if (row && (*row)[0] > 0)
    return std::max(0.0, (*row)[0] * sum + (*row)[1] * mu + (*row)[2] * mv) * power / (double(r) * r);
  return sum * power / double(area);
}

// The standard error of a side's E from its sum and sum of squares over N photons (the independent
// terms of the sums): (P/A) sqrt(sq - sum^2 / N) for the plain estimate (issue 15). The fit's a
// weighs each crossing by h(q) = c0 + c.q instead, whose mean square over a uniform density is
// c0 (A/r^2) = kappa times that of 1: its standard error is taken as sqrt(kappa) times the plain
// one (exact where the crossings spread evenly over the free region).
double side_stderr(double sum, double sq, const std::array<double, 3>* row, double power, float area, float r,
                   double n) {
  const double plain = power / double(area) * std::sqrt(std::max(0.0, sq - sum * sum / n));
  if (row && (*row)[0] > 0) return plain * std::sqrt((*row)[0] * double(area) / (double(r) * r));
  return plain;
}

// Irradiance of vertex v, both sides, per channel.
void vertex_irradiance(const VertexSums& sums, const DiscSides& d, size_t v, double power,
                       std::array<double, 3>& front, std::array<double, 3>& back) {
  const float r = d.radius[v];
  const std::array<double, 3>* fit = d.fit.empty() ? nullptr : &d.fit[v];
  const std::array<double, 3>* fit_back = d.fit_back.empty() ? nullptr : &d.fit_back[v];
  for (int c = 0; c < 3; ++c) {
    front[c] = side_irradiance(sums.sum[v][c], sums.mom_u[v][c], sums.mom_v[v][c], fit, power, d.area[v], r);
    back[c] = side_irradiance(sums.sum_back[v][c], sums.mom_u_back[v][c], sums.mom_v_back[v][c], fit_back, power,
                              d.area_back[v], r);
  }
}

// Stage: E at every vertex, both sides, per channel (sum * power / disc area, segments carrying
// power in units of `power` W, or the local-linear fit at a clipped disc), with its standard error
// (side_stderr; photons: the N independent terms of the sums). Also after each round, for the
// error reached.
void set_irradiance(const VertexSums& sums, const DiscSides& sides, double power, uint64_t photons, Solution& sol) {
  const size_t nv = sums.size();
  for (auto* q : {&sol.irradiance, &sol.irradiance_back, &sol.irradiance_stderr, &sol.irradiance_stderr_back})
    q->resize(nv);
  const double n = double(std::max<uint64_t>(photons, 1));
  for (size_t v = 0; v < nv; ++v) {
    vertex_irradiance(sums, sides, v, power, sol.irradiance[v], sol.irradiance_back[v]);
    const float r = sides.radius[v];
    const std::array<double, 3>* fit = sides.fit.empty() ? nullptr : &sides.fit[v];
    const std::array<double, 3>* fit_back = sides.fit_back.empty() ? nullptr : &sides.fit_back[v];
    for (int c = 0; c < 3; ++c) {
      sol.irradiance_stderr[v][c] = side_stderr(sums.sum[v][c], sums.sq[v][c], fit, power, sides.area[v], r, n);
      sol.irradiance_stderr_back[v][c] =
          side_stderr(sums.sum_back[v][c], sums.sq_back[v][c], fit_back, power, sides.area_back[v], r, n);
    }
  }
}

// Stage: B = pi Le + rho E, on both sides, rho from Kd or the texture around the vertex (E from
// set_irradiance). Emitters emit along the counter-clockwise normal of their faces (or both ways
// with two_sided_emitters): pi Le goes to the side whose normal agrees with that of the vertex's
// faces.
void finish(const Scene& scene, const Options& o, const VertexSums& sums, DiscSides sides, Solution& sol) {
  const SampleMesh& m = sol.mesh;
  const size_t nv = m.size();
  for (auto* q : {&sol.radiosity, &sol.radiosity_back}) q->resize(nv);
  sol.hits = sums.hits;
  sol.hits_back = sums.hits_back;
  for (const auto* f : {&sides.fit, &sides.fit_back})
    for (const auto& row : *f) sol.stats.fitted_vertices += row[0] > 0;
  const std::vector<float3> fn = m.winding_normals();
  const std::vector<std::array<float, 3>> rho = vertex_reflectance(scene, m);
  for (size_t v = 0; v < nv; ++v) {
    const Material& mat = scene.materials[m.material[v]];
    const bool front_emits = o.two_sided_emitters || dot(fn[v], m.nrm[v]) >= 0.f;
    const bool back_emits = o.two_sided_emitters || dot(fn[v], m.nrm[v]) < 0.f;
    for (int c = 0; c < 3; ++c) {
      sol.radiosity[v][c] = (front_emits ? M_PI * mat.ke[c] : 0.0) + rho[v][c] * sol.irradiance[v][c];
      sol.radiosity_back[v][c] = (back_emits ? M_PI * mat.ke[c] : 0.0) + rho[v][c] * sol.irradiance_back[v][c];
    }
  }
  sol.disc_radius = std::move(sides.radius);
  sol.disc_area = std::move(sides.area);
  sol.disc_area_back = std::move(sides.area_back);
}

// Appends the sums of vertices estimated after the first ones.
void append_sums(VertexSums& all, const VertexSums& more) {
  auto cat = [](auto& a, const auto& b) { a.insert(a.end(), b.begin(), b.end()); };
  cat(all.sum, more.sum), cat(all.sum_back, more.sum_back);
  cat(all.mom_u, more.mom_u), cat(all.mom_v, more.mom_v), cat(all.mom_u_back, more.mom_u_back);
  cat(all.mom_v_back, more.mom_v_back);
  cat(all.sq, more.sq), cat(all.sq_back, more.sq_back);
  cat(all.hits, more.hits), cat(all.hits_back, more.hits_back), cat(all.cand, more.cand);
  cat(all.corrected, more.corrected);
}

constexpr uint64_t kDefaultMaxVertices = 500000;

// The refinement's criterion from the current estimate: per vertex the luminance of E on its lit
// side and its standard error (side_stderr, from the sums of squares of issue 15; the luminance of
// the channels' errors, which bounds the error of the luminance). Triangles are split where
// vertices disagree by more than 3 combined standard errors (noise alone: about 1 pair in 370),
// edges longer than 8 r always (light can change unseen inside them), edges up to r never (discs
// closer than r share most crossings).
RefineCriterion refine_criterion(const VertexSums& sums, const DiscSides& d, double power, uint64_t photons,
                                 size_t budget) {
  RefineCriterion c;
  c.radius = d.radius;  // edges measured in the radii of their ends
  c.min_edge = 1;
  c.coarse_edge = 8;
  c.max_vertices = budget;
  const size_t n = sums.size();
  const double np = double(std::max<uint64_t>(photons, 1));
  c.value.resize(n);
  c.sigma.resize(n);
  auto lum = [](const std::array<double, 3>& x) { return luminance({float(x[0]), float(x[1]), float(x[2])}); };
  for (size_t v = 0; v < n; ++v) {
    std::array<double, 3> f, b;
    vertex_irradiance(sums, d, v, power, f, b);
    const float r = d.radius[v];
    const bool back = lum(b) > lum(f);
    const auto& fits = back ? d.fit_back : d.fit;
    const std::array<double, 3>* row = fits.empty() ? nullptr : &fits[v];
    std::array<double, 3> se;
    for (int k = 0; k < 3; ++k)
      se[k] = back ? side_stderr(sums.sum_back[v][k], sums.sq_back[v][k], row, power, d.area_back[v], r, np)
                   : side_stderr(sums.sum[v][k], sums.sq[v][k], row, power, d.area[v], r, np);
    c.value[v] = lum(back ? b : f);
    c.sigma[v] = lum(se);
  }
  return c;
}

// Stage (--refine auto): rounds of splitting (adaptive_refine.h), each estimating its new vertices
// from the same photons: the kept segments of a one-pass, one-round run, or every pass of every
// round traced again (the same photons, bit for bit). A new vertex gets exactly what a solve on the refined mesh would give it:
// the same crossings (its free region is probed among all triangles of the refined mesh, its back
// side estimated when its mesh's is), summed in the order of its own buckets.
void refine_adaptively(const Scene& scene, const Options& o, const Tracer& tracer, Estimator& backend,
                       const Pilot& pilot, const MemoryPlan& plan, uint64_t rounds, Segments& segs,
                       VertexSums& sums, DiscSides& sides, double power, Solution& sol, const Logger& log) {
  Stats& st = sol.stats;
  SampleMesh& m = sol.mesh;
  const float r = float(st.radius);  // the median: sizes the bucket cells
  const size_t budget = std::min<size_t>(o.max_vertices ? o.max_vertices : kDefaultMaxVertices, max_sample_vertices(o));
  const double rays = std::min(1e15, pilot.segments_per_photon * double(ceil_div(o.photons, plan.passes)));
  const std::vector<float3> tri_n = scene.face_normals();
  const auto t0 = Clock::now();
  for (int round = 0; round < 64; ++round) {
    const size_t first = m.size();
    std::vector<std::array<uint32_t, 2>> parents;
    if (refine_round(m, refine_criterion(sums, sides, power, st.photons, budget), &parents) == 0) break;
    std::vector<uint32_t> ids(m.size() - first);
    SampleMesh added;
    std::vector<uint8_t> two_sided(ids.size());
    std::vector<float> radii(ids.size());  // a new vertex's: the mean of its edge's ends'
    for (size_t k = 0; k < ids.size(); ++k) {
      radii[k] = 0.5f * (sides.radius[parents[k][0]] + sides.radius[parents[k][1]]);
      const uint32_t v = ids[k] = uint32_t(first + k);
      added.pos.push_back(m.pos[v]), added.nrm.push_back(m.nrm[v]);
      added.mesh.push_back(m.mesh[v]), added.material.push_back(m.material[v]);
      two_sided[k] = pilot.mesh_two_sided.empty() ? 0 : pilot.mesh_two_sided[m.mesh[v]];
    }
    sol.two_sided.insert(sol.two_sided.end(), two_sided.begin(), two_sided.end());
    DiscClips clips = o.crease_fix ? compute_disc_clips(tracer, m, radii, float(o.crease_degrees), two_sided, &ids)
                                   : whole_discs(added, radii, two_sided);
    st.clipped_vertices += clips.clipped();
    DiscEstimator est(backend, added, std::move(clips), tri_n, disc_setup(o, r, scene.radius, st.channels, size_t(rays)));
    VertexSums more(ids.size());
    PassCounters pc;
    const std::string label = "estimating round " + std::to_string(round + 1);
    if (plan.passes == 1 && rounds == 1) {
      est.add_pass(segs, more, pc, label, o.progress);
    } else {
      for (uint64_t k = 0; k < rounds; ++k)
        for (uint64_t pass = 0; pass < plan.passes; ++pass) {
          trace_pass(tracer, o, k, pass, plan.passes, segs);
          est.add_pass(segs, more, pc, pass_label(label.c_str(), k, rounds > 1, pass, plan.passes), o.progress);
        }
    }
    append_sums(sums, more);
    sides.append(est, o.moment_fit);
    ++st.refine_rounds;
    if (log) log("refinement round " + std::to_string(round + 1) + ": " + std::to_string(ids.size()) + " vertices added");
  }
  st.refined_vertices = m.size() - st.vertices;
  st.vertices = m.size();
  st.triangles = m.tris.size();
  st.refine_seconds = since(t0);
}

// The whole solve on sample points `mesh`, refined afterwards when `o.refine` says so (on rank 0
// alone, which holds the run's sums, when ranks share it).
Solution solve_points(const Scene& scene, const Options& options, SampleMesh mesh, const Logger& log, Ranks* ranks) {
  const auto t_start = Clock::now();
  RankSplit split(ranks);
  // Shared by K ranks, the run has at least K passes, each rank one or more of them; the frames
  // are sized for them as in a single-process run of that many passes.
  Options o = options;
  o.passes = std::max<uint64_t>(o.passes, uint64_t(split.size()));
  validate(o);
  check_lights(scene, o);
  Solution sol;
  Stats& st = sol.stats;
  choose_disc(scene, o, st);
  sol.mesh = std::move(mesh);
  st.vertices = sol.mesh.size();
  st.triangles = sol.mesh.tris.size();

  auto t0 = Clock::now();
  auto tracer = std::make_unique<Tracer>(scene, distant_lights(o, largest_radius(scene, o)), o.two_sided_emitters);
  tracer->set_skip_convex_second_hits(o.skip_convex_second_hits);
  st.embree_seconds = since(t0);
  const auto t_pilot = Clock::now();
  Pilot pilot = trace_pilot(*tracer, sol.mesh, o, st);
  st.pilot_seconds = since(t_pilot);
  sol.two_sided = pilot.two_sided;
  // The estimator's setup can take seconds (crease probes on a large scene, PoCL compiling the
  // kernels with an empty cache): say so before it starts.
  if (log && o.estimator == EstimatorKind::Tpde)
    log(std::string("preparing the estimator: crease probes, bucket frames") +
        (o.device.kind == DeviceSpec::Kind::Cpu ? "" : ", OpenCL kernels (compiled on first use, then cached)"));
  EstimatorSetup est = make_pass_estimator(scene, sol.mesh, *tracer, o, pilot, st);
  st.device = est.pass->name();
  if (log) log("device: " + st.device);
  st.build_seconds += since(t0);

  MemoryPlan plan = plan_passes(est, pilot, o, sol.mesh, st, log);
  // The ranks run rank 0's plan (each measures its own resident memory; they must split alike).
  plan.passes = std::max<uint64_t>(split.agree(plan.passes), uint64_t(split.size()));
  Segments().swap(pilot.segs);
  // Rounds of o.photons each until the stop rule says so (one round without a target or limit).
  VertexSums sums(sol.mesh.size());
  Segments segs;
  segs.reserve(plan.segments_per_pass);  // address space only until written: no growth by copying
  PassCounters pc;
  RoundStop stop(o);
  DiscSides sides;
  sides.append(*est.pass, o.moment_fit);
  const double unit_power = tracer->power_scale() * double(power_unit(o.photons));
  for (uint64_t round = 0;; ++round) {
    const auto t_round = Clock::now();
    run_passes(*tracer, *est.pass, o, plan.passes, round, sums, segs, pc, sol, split, log);
    if (!in_rounds(o)) break;
    // Rank 0 alone holds the run's sums: it decides whether to stop, and the others follow.
    if (split.rank() != 0) {
      const bool done = split.agree(0) != 0;
      stop.follow(round, done);
      if (done) break;
      continue;
    }
    set_irradiance(sums, sides, unit_power / double(st.photons), st.photons, sol);
    const double error = error_summary(sol).rms;
    if (log) {
      char line[128];
      std::snprintf(line, sizeof line, "round %llu: %llu photons, relative standard error %.3g%%",
                    (unsigned long long)(round + 1), (unsigned long long)st.photons, 100 * error);
      log(line);
    }
    if (split.agree(stop.done(round, error, since(t_round), since(t_start)) ? 1 : 0)) break;
  }
  count_passes(pc, sums, st);
  split.gather_seconds(st);
  st.rounds = stop.rounds(), st.stopped_by = stop.reason();
  st.convex_meshes = tracer->convex_meshes();
  check_leak(*tracer, sol);
  st.device_bytes = est.pass->device_bytes();
  const double power = unit_power / double(st.photons);
  est.pass.reset();  // the buckets, tiles and device go before the solution is built
  if (o.refine == Refine::Auto && est.backend && split.rank() == 0)
    refine_adaptively(scene, o, *tracer, *est.backend, pilot, plan, st.rounds, segs, sums, sides, power, sol, log);
  Segments().swap(segs);
  est.backend.reset();
  tracer.reset();
  set_irradiance(sums, sides, power, st.photons, sol);
  finish(scene, o, sums, std::move(sides), sol);
  const ErrorSummary es = error_summary(sol);
  st.error_sides = es.sides;
  st.error_rms = es.rms, st.error_p50 = es.p50, st.error_p90 = es.p90, st.error_p99 = es.p99, st.error_max = es.max;
  st.total_seconds = since(t_start);
  return sol;
}

}  // namespace

// The radius rule fitted by bench/sweep.sh (bench/plot_sweep.py; docs/accuracy.md):
// r / R = 0.038 (N / 1e6)^(-1/6). Bias grows as r^2 and noise as 1 / (r sqrt(N)), so the squared
// error is least at r ~ N^(-1/6); the constant is the fit to the best radii of the exact scenes
// with a bias term (light over a floor, low occluder).
float default_radius(const Scene& s, uint64_t photons) {
  return float(0.038 * double(s.radius) * std::pow(double(std::max<uint64_t>(photons, 1)) / 1e6, -1.0 / 6.0));
}

Solution solve(const Scene& scene, const Options& o, const Logger& log, Ranks* ranks) {
  validate(o);
  check_lights(scene, o);
  Stats st;
  SampleMesh mesh = sample_points(scene, o, st);
  return solve_points(scene, o, std::move(mesh), log, ranks);
}

Solution solve_on(const Scene& scene, const Options& o, SampleMesh points, const Logger& log, Ranks* ranks) {
  return solve_points(scene, o, std::move(points), log, ranks);
}

}  // namespace tpde
