// The solve as a sequence of named stages: check the options, choose the radius and tolerance,
// build the sample mesh, set up the tracer, trace a pilot (segments per photon; the meshes photons
// reach from behind), set up the estimator (device, disc clips of both sides, frames and tiles),
// plan the passes within the memory, run them (trace, then estimate), release what the passes
// held, and turn the sums into irradiance and radiosity.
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

std::string pass_label(const char* phase, uint64_t pass, uint64_t passes) {
  return passes > 1 ? std::string(phase) + " " + std::to_string(pass + 1) + "/" + std::to_string(passes) : phase;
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
// passes, so the back sides chosen do not depend on them). A mesh no pilot photon hits from behind
// gets no back-side estimate: in a consistently wound room that is every wall, whose back faces
// the outside.
Pilot trace_pilot(const Tracer& tracer, const SampleMesh& mesh, const Options& o, Stats& st) {
  Pilot p;
  p.two_sided.assign(mesh.size(), 0);
  TraceConfig pc;
  pc.seed = o.seed;
  pc.count = p.photons = std::min<uint64_t>(o.photons, kPilotPhotons);
  pc.total_photons = o.photons;
  pc.max_bounces = o.max_bounces;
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

// Stage: the number of passes (--passes, raised by --memory when one pass would not fit; without
// a budget, a pass the machine cannot hold is refused before any work).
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
  if (o.memory) st.memory_passes = plan.passes;
  if (log && plan.passes != o.passes) log("--memory: " + std::to_string(plan.passes) + " passes");
  return plan;
}

// Stage: one pass's photons (common/counts.h pass_photons) into `segs`.
TraceStats trace_pass(const Tracer& tracer, const Options& o, uint64_t pass, uint64_t passes, Segments& segs) {
  const PhotonRange range = pass_photons(o.photons, pass, passes);
  TraceConfig tc;
  tc.seed = o.seed;
  tc.first_photon = range.first;
  tc.count = range.count;
  tc.total_photons = o.photons;
  tc.max_bounces = o.max_bounces;
  segs.clear();
  Progress prog(pass_label("tracing", pass, passes), tc.count, o.progress, "photons");
  return tracer.trace(tc, segs, &prog);
}

// Stage: every pass, traced then estimated; the sums add up over the passes.
VertexSums run_passes(const Tracer& tracer, PassEstimator& est, const Options& o, const MemoryPlan& plan,
                      size_t vertices, Solution& sol, const Logger& log) {
  Stats& st = sol.stats;
  const uint64_t passes = plan.passes;
  VertexSums sums(vertices);
  Segments segs;
  segs.reserve(plan.segments_per_pass);  // address space only until written: no growth by copying
  PassCounters pc;
  for (uint64_t pass = 0; pass < passes; ++pass) {
    const auto t0 = Clock::now();
    const TraceStats ts = trace_pass(tracer, o, pass, passes, segs);
    st.trace_seconds += since(t0);
    st.photons += ts.photons, st.segments += ts.segments;
    st.capped_photons += ts.capped, st.escaped_segments += ts.escaped;
    st.local_segments += ts.local_segments, st.local_escaped_segments += ts.local_escaped;
    st.distant_photons += ts.distant_photons, st.distant_missed_photons += ts.distant_missed;
    st.second_hits_skipped += ts.convex_first_hits;
    if (pass == 0 && ts.local_photons > 0 && ts.lost == ts.local_photons)
      sol.warnings.push_back("every photon left the scene on its first segment: do the emitters face away from all "
                             "geometry? (Ke is emitted along the counter-clockwise normal)");
    est.add_pass(segs, sums, pc, pass_label("estimating", pass, passes), o.progress);
    if (log && passes > 1)
      log("pass " + std::to_string(pass + 1) + "/" + std::to_string(passes) + ": " + std::to_string(ts.segments) +
          " segments");
  }
  st.passes = passes;
  st.build_seconds += pc.build_seconds();
  st.bucket_seconds = pc.bucket_seconds;
  st.pair_seconds = pc.pair_seconds;
  st.estimate_seconds += pc.estimate_seconds;
  st.binned_rays = pc.binned_rays;
  st.dropped_copies = pc.dropped_copies;
  st.bucket_bytes = pc.bucket_bytes;
  st.patches_per_face = pc.patches_per_face;
  st.slabs = pc.slabs;
  for (size_t v = 0; v < vertices; ++v) {
    st.hits += sums.hits[v] + sums.hits_back[v];
    st.back_hits += sums.hits_back[v];
    st.candidates += sums.cand[v];
    st.boundary_corrected += sums.corrected[v];
  }
  return sums;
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

// Stage: E = sum * power / disc area (segments carry power in units of the scene's, `power` W),
// B = pi Le + rho E, on both sides, rho from Kd or the texture around the vertex. Emitters emit
// along the counter-clockwise normal of their faces (or both ways with two_sided_emitters): pi Le
// goes to the side whose normal agrees with that of the vertex's faces.
void finish(const Scene& scene, const Options& o, const VertexSums& sums, std::vector<float> area,
            std::vector<float> area_back, double power, Solution& sol) {
  const SampleMesh& m = sol.mesh;
  const size_t nv = m.size();
  for (auto* q : {&sol.irradiance, &sol.irradiance_back, &sol.radiosity, &sol.radiosity_back}) q->resize(nv);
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
    const double front = power / double(sol.disc_area[v]), back = power / double(sol.disc_area_back[v]);
    for (int c = 0; c < 3; ++c) {
      sol.irradiance[v][c] = sums.sum[v][c] * front;
      sol.irradiance_back[v][c] = sums.sum_back[v][c] * back;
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

Solution solve(const Scene& scene, const Options& o, const Logger& log) {
  const auto t_start = Clock::now();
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
  // The estimator's setup can take seconds (crease probes on a large scene, PoCL compiling the
  // kernels with an empty cache): say so before it starts.
  if (log && o.estimator == EstimatorKind::Tpde)
    log(std::string("preparing the estimator: crease probes, bucket frames") +
        (o.device.kind == DeviceSpec::Kind::Cpu ? "" : ", OpenCL kernels (compiled on first use, then cached)"));
  EstimatorSetup est = make_pass_estimator(scene, sol.mesh, *tracer, o, pilot, st);
  st.device = est.pass->name();
  if (log) log("device: " + st.device);
  st.build_seconds += since(t0);

  const MemoryPlan plan = plan_passes(est, pilot, o, sol.mesh, st, log);
  Segments().swap(pilot.segs);
  const VertexSums sums = run_passes(*tracer, *est.pass, o, plan, sol.mesh.size(), sol, log);
  st.convex_meshes = tracer->convex_meshes();
  check_leak(*tracer, sol);
  st.device_bytes = est.pass->device_bytes();
  std::vector<float> area = est.pass->disc_area(), area_back = est.pass->disc_area_back();
  const double power = tracer->power_scale();
  est.pass.reset();  // the buckets, tiles and device go before the solution is built
  est.backend.reset();
  tracer.reset();
  finish(scene, o, sums, std::move(area), std::move(area_back), power, sol);
  st.total_seconds = since(t_start);
  return sol;
}

}  // namespace tpde
