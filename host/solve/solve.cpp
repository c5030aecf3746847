// The solve as a sequence of named stages: check the options, choose the radius and tolerance,
// build the sample mesh, set up the tracer, trace a pilot (segments per photon; the meshes photons
// reach from behind), set up the estimator (device, disc clips of both sides, frames and tiles),
// plan the passes within the memory, run them (trace, then estimate; in rounds until an error or a
// time is reached, solve/rounds.h), release what the passes held, and turn the sums into
// irradiance and radiosity. Shared by ranks (tpde/ranks.h), each rank runs its passes and rank 0
// adds their sums in pass order (solve/rank_split.h).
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
#include "estimate/photon_map.h"
#include "scene/texture.h"
#include "solve/memory_plan.h"
#include "solve/rank_split.h"
#include "solve/rounds.h"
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

// Stage: the disc radius, the plane tolerance (kernels/disc_math.h; its disc term, the vertex's
// own coordinates add theirs), the channels and the corrections, as the statistics report them.
void choose_disc(const Scene& scene, const Options& o, Stats& st) {
  const float r = o.radius > 0 ? float(o.radius) : default_radius(scene, o.photons);
  st.radius = r;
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
};

// Stage: the pilot, photons [0, min(N, kPilotPhotons)) of the run itself (the same whatever the
// passes, so the back sides chosen do not depend on them; in rounds, N is the photons there may
// be: every round's photons follow the first's). A mesh no pilot photon hits from behind
// gets no back-side estimate: in a consistently wound room that is every wall, whose back faces
// the outside.
Pilot trace_pilot(const Tracer& tracer, const SampleMesh& mesh, const Options& o, Stats& st) {
  Pilot p;
  p.two_sided.assign(mesh.size(), 0);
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
  for (uint64_t h : ts.back_hits) st.two_sided_meshes += h > 0;
  for (size_t v = 0; v < mesh.size(); ++v) {
    p.two_sided[v] = ts.back_hits[mesh.mesh[v]] > 0;
    st.two_sided_vertices += p.two_sided[v];
  }
  return p;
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
  const float r = float(st.radius);
  if (o.estimator == EstimatorKind::PhotonMap) {
    e.pass = std::make_unique<PhotonMapEstimator>(mesh, r, pilot.two_sided);
    return e;
  }
  e.backend = make_estimator(o.device, o.memory);
  const auto t0 = Clock::now();
  DiscClips clips = o.crease_fix ? compute_disc_clips(tracer, mesh, r, float(o.crease_degrees), pilot.two_sided)
                                 : whole_discs(mesh, r, pilot.two_sided);
  st.clipped_vertices = clips.clipped();
  st.clip_seconds = since(t0);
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

// Stage: E = sum * power / disc area (segments carry power in units of the scene's, `power` W per
// unit), and its standard error from the sums of squares (photons: the N independent terms of the
// sums), on both sides. Also after each round, for the error reached.
void set_irradiance(const VertexSums& sums, const std::vector<float>& area, const std::vector<float>& area_back,
                    double power, uint64_t photons, Solution& sol) {
  const size_t nv = sums.size();
  for (auto* q : {&sol.irradiance, &sol.irradiance_back, &sol.irradiance_stderr, &sol.irradiance_stderr_back})
    q->resize(nv);
  const double n = double(std::max<uint64_t>(photons, 1));
  auto stderr_of = [n](double sum, double sq, double scale) { return scale * std::sqrt(std::max(0.0, sq - sum * sum / n)); };
  for (size_t v = 0; v < nv; ++v) {
    const double front = power / double(area[v]), back = power / double(area_back[v]);
    for (int c = 0; c < 3; ++c) {
      sol.irradiance[v][c] = sums.sum[v][c] * front;
      sol.irradiance_back[v][c] = sums.sum_back[v][c] * back;
      sol.irradiance_stderr[v][c] = stderr_of(sums.sum[v][c], sums.sq[v][c], front);
      sol.irradiance_stderr_back[v][c] = stderr_of(sums.sum_back[v][c], sums.sq_back[v][c], back);
    }
  }
}

// Stage: B = pi Le + rho E, on both sides, rho from Kd or the texture around the vertex. Emitters
// emit along the counter-clockwise normal of their faces (or both ways with two_sided_emitters):
// pi Le goes to the side whose normal agrees with that of the vertex's faces.
void finish(const Scene& scene, const Options& o, const VertexSums& sums, std::vector<float> area,
            std::vector<float> area_back, Solution& sol) {
  const SampleMesh& m = sol.mesh;
  const size_t nv = m.size();
  for (auto* q : {&sol.radiosity, &sol.radiosity_back}) q->resize(nv);
  sol.hits = sums.hits;
  sol.hits_back = sums.hits_back;
  sol.disc_area = std::move(area);
  sol.disc_area_back = std::move(area_back);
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
}

}  // namespace

// The radius rule fitted by bench/sweep.sh (bench/plot_sweep.py; docs/accuracy.md):
// r / R = 0.038 (N / 1e6)^(-1/6). Bias grows as r^2 and noise as 1 / (r sqrt(N)), so the squared
// error is least at r ~ N^(-1/6); the constant is the fit to the best radii of the exact scenes
// with a bias term (light over a floor, low occluder).
float default_radius(const Scene& s, uint64_t photons) {
  return float(0.038 * double(s.radius) * std::pow(double(std::max<uint64_t>(photons, 1)) / 1e6, -1.0 / 6.0));
}

Solution solve(const Scene& scene, const Options& options, const Logger& log, Ranks* ranks) {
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
  sol.mesh = sample_points(scene, o, st);

  auto t0 = Clock::now();
  auto tracer = std::make_unique<Tracer>(scene, distant_lights(o, float(st.radius)), o.two_sided_emitters);
  tracer->set_skip_convex_second_hits(o.skip_convex_second_hits);
  st.embree_seconds = since(t0);
  const auto t_pilot = Clock::now();
  Pilot pilot = trace_pilot(*tracer, sol.mesh, o, st);
  st.pilot_seconds = since(t_pilot);
  sol.two_sided = pilot.two_sided;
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
    set_irradiance(sums, est.pass->disc_area(), est.pass->disc_area_back(), unit_power / double(st.photons), st.photons,
                   sol);
    const double error = error_summary(sol).rms;
    if (log) {
      char line[128];
      std::snprintf(line, sizeof line, "round %llu: %llu photons, relative standard error %.3g%%",
                    (unsigned long long)(round + 1), (unsigned long long)st.photons, 100 * error);
      log(line);
    }
    if (split.agree(stop.done(round, error, since(t_round), since(t_start)) ? 1 : 0)) break;
  }
  Segments().swap(segs);
  count_passes(pc, sums, st);
  split.gather_seconds(st);
  st.rounds = stop.rounds(), st.stopped_by = stop.reason();
  st.convex_meshes = tracer->convex_meshes();
  check_leak(*tracer, sol);
  st.device_bytes = est.pass->device_bytes();
  std::vector<float> area = est.pass->disc_area(), area_back = est.pass->disc_area_back();
  est.pass.reset();  // the buckets, tiles and device go before the solution is built
  est.backend.reset();
  tracer.reset();
  set_irradiance(sums, area, area_back, unit_power / double(st.photons), st.photons, sol);
  finish(scene, o, sums, std::move(area), std::move(area_back), sol);
  const ErrorSummary es = error_summary(sol);
  st.error_sides = es.sides;
  st.error_rms = es.rms, st.error_p50 = es.p50, st.error_p90 = es.p90, st.error_p99 = es.p99, st.error_max = es.max;
  st.total_seconds = since(t_start);
  return sol;
}

}  // namespace tpde
