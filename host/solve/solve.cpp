// The solve as a sequence of named stages: check the options, choose the radius and tolerance,
// build the sample mesh, set up the tracer, trace a pilot (segments per photon; the meshes photons
// reach from behind), set up the estimator (device, disc clips of both sides, frames and tiles),
// plan the passes within the memory, run them (trace, then estimate; in rounds until an error or a
// time is reached: solve/rounds.h, rounds.cpp), refine the mesh where the light changes (--refine
// auto: new vertices estimated from the same photons, refinement.cpp), release what the passes
// held, and turn the sums into irradiance and radiosity. Shared by ranks (tpde/ranks.h), each rank
// runs its passes and rank 0 adds their sums in pass order (solve/rank_split.h), then refines alone.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include <tpde/load.h>
#include <tpde/solution.h>

#include <tpde/devices.h>
#include "common/counts.h"
#include "common/process_memory.h"
#include "common/progress.h"
#include "common/run_eta.h"
#include "common/vec.h"
#include "estimate/disc_estimator.h"
#include "estimate/moment_fit.h"
#include "estimate/photon_map.h"
#include "scene/contact_corners.h"
#include "scene/contact_flips.h"
#include "scene/contact_split.h"
#include "scene/texture.h"
#include "scene/texture_mips.h"
#include "solve/back_sides.h"
#include "solve/directional.h"
#include "solve/memory_plan.h"
#include "solve/rank_split.h"
#include "solve/refinement.h"
#include "solve/replicate_error.h"
#include "solve/rounds.h"
#include "solve/sides.h"
#include "solve/smoothing_bias.h"
#include "solve/vertex_radius.h"
#include "trace/direct_light.h"
#include "trace/light_groups.h"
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
  throw InputError(scene.path, 0,
                   "no emitter: no face has a material with Ke > 0 and non-zero area, and there is no sky or sun");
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
  for (const char* name :
       {o.concave_fix ? "concave" : "", o.boundary_fix ? "boundary" : "", o.crease_fix ? "crease" : ""})
    if (*name && !pm) st.corrections += (st.corrections.empty() ? "" : ",") + std::string(name);
  if (st.corrections.empty()) st.corrections = "none";
}

// Stage: the sample points (the mesh vertices, refined to --max-edge, within what the memory holds).
SampleMesh sample_points(const Scene& scene, const Options& o, Stats& st) {
  size_t duplicates = 0;
  SampleMesh m = build_sample_mesh(scene, float(o.crease_degrees), &duplicates);
  st.duplicate_faces = duplicates;
  if (o.max_edge > 0) {
    try {
      refine_max_edge(m, float(o.max_edge), max_sample_vertices(o));
    } catch (const std::runtime_error& e) {
      // Say what the budget is and how to raise it.
      const uint64_t budget = sample_memory_budget(o);
      char b[256];
      std::snprintf(b, sizeof b, " at up to %llu bytes each beside the %.0f MB already held, within %s of %.0f MB%s",
                    (unsigned long long)sample_vertex_bytes(o), double(resident_bytes()) / 1e6,
                    o.memory ? "--memory" : "the memory planned without --memory", double(budget) / 1e6,
                    o.memory ? "" : " (--memory raises it)");
      throw std::runtime_error(e.what() + std::string(b));
    }
  }
  if (o.contact_split) {
    // Down to a sixteenth of the disc radius: finer, the discs of both sides see the same crossings.
    // The corners first, so that the splits can run the contact lines into them.
    const auto t0 = Clock::now();
    const ContactFinder contacts(scene, float(o.crease_degrees));
    const float min_edge = scene_radius_rule(scene, o) / 16.f;
    const size_t first = m.size();
    st.contact_vertices = insert_contact_corners(m, scene, contacts, min_edge);
    st.contact_vertices += split_contacts(m, contacts, min_edge, 4);
    flip_contact_triangles(m, first, contacts);
    st.contact_seconds = since(t0);
  }
  st.vertices = m.size();
  st.triangles = m.tris.size();
  return m;
}

constexpr uint64_t kPilotPhotons = 65536;

// What the first photons of the run tell before it starts.
struct Pilot {
  Segments segs;  // their segments (the memory plan buckets them)
  uint64_t photons = 0;
  double segments_per_photon = 0;
  std::vector<uint8_t> two_sided;   // per sample vertex: its back side is estimated (back_sides.h)
  std::vector<uint64_t> back_hits;  // per scene triangle: pilot segments that hit it from behind
};

// Stage: the pilot, photons [0, min(N, kPilotPhotons)) of the run itself (the same whatever the
// passes, so the back sides chosen do not depend on them; in rounds, N is the photons there may
// be: every round's photons follow the first's). A vertex with no face of its mesh hit from
// behind within a disc radius gets no back-side estimate: in a consistently wound room that is
// every wall, whose back faces the outside.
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
  TraceStats ts = tracer.trace(pc, p.segs);
  p.segments_per_photon = double(ts.segments) / double(pc.count);
  if (o.one_sided) return p;
  p.back_hits = std::move(ts.back_hits);
  const Scene& scene = tracer.scene();
  std::vector<uint8_t> mesh_hit(scene.meshes.size(), 0);
  for (size_t t = 0; t < p.back_hits.size(); ++t) mesh_hit[scene.triangles[t].mesh] |= p.back_hits[t] > 0;
  for (const uint8_t h : mesh_hit) st.two_sided_meshes += h;
  // Within the scene-wide radius, not the pilot rule's widest (5 times it): a wider search finds
  // shells hit from behind beyond their solids (Sibenik's roof) and reads their backs as lit.
  p.two_sided = back_sides(tracer, p.back_hits, mesh, 0, scene_radius_rule(scene, o));
  for (const uint8_t t : p.two_sided) st.two_sided_vertices += t;
  return p;
}

// Stage: each vertex's radius and its discs' free regions (the crease correction's probes, or
// whole discs): --radius or the sphere rule everywhere, or from the pilot (vertex_radius.h; on
// the CPU, the same for every device and rank), which probes its representatives' wide discs
// (radius r_max); those are then cut to the representatives' radii and every other disc is probed
// to its own (a probe's cost grows with its length, and most radii are well under r_max, so
// probing every vertex to r_max and cutting the discs would cost more).
DiscClips choose_discs(const SampleMesh& mesh, const Tracer& tracer, const Options& o, const Pilot& pilot, Stats& st) {
  const Scene& scene = tracer.scene();
  const float r0 = scene_radius_rule(scene, o);
  const bool probed = o.crease_fix && o.estimator == EstimatorKind::Tpde;
  // The discs of radii r at the vertices `only` (all: null), indexed by position in it.
  auto discs = [&](std::vector<float> r, const std::vector<uint32_t>* only, float hair_radius) {
    std::vector<uint8_t> two_sided = pilot.two_sided;
    if (only) {
      two_sided.resize(only->size());
      for (size_t k = 0; k < only->size(); ++k) two_sided[k] = pilot.two_sided[(*only)[k]];
    }
    if (probed)
      return compute_disc_clips(tracer, mesh, std::move(r), float(o.crease_degrees), std::move(two_sided), only,
                                hair_radius);
    SampleMesh count;
    count.pos.resize(r.size());
    return whole_discs(count, std::move(r), std::move(two_sided));
  };
  auto t0 = Clock::now();
  if (!pilot_rule(o)) {
    DiscClips clips = discs(std::vector<float>(mesh.size(), r0), nullptr, 0.f);
    st.clip_seconds = since(t0);
    return clips;
  }
  double wide_seconds = 0;
  const float r_max = largest_radius(scene, o);
  DiscClips wide_kept;  // the representatives' wide discs, probed: cut to their radii below
  std::vector<uint32_t> wide_ids;
  const WideDiscs wide = [&](const std::vector<uint32_t>& ids) -> const DiscClips& {
    const auto t = Clock::now();
    wide_kept = discs(std::vector<float>(ids.size(), r_max), &ids, 0.f);
    wide_ids = ids;
    wide_seconds += since(t);
    return wide_kept;
  };
  std::vector<float> r =
      pilot_radii(scene, mesh, pilot.segs, pilot.photons, o.photons, radius_bounds(r0), o, st.channels, wide);
  st.radius_seconds = since(t0) - wide_seconds;
  st.radius = median_radius(r);
  st.eps = plane_tolerance(float(st.radius));
  if (!r.empty()) {
    st.radius_min = *std::min_element(r.begin(), r.end());
    st.radius_max = *std::max_element(r.begin(), r.end());
  }
  t0 = Clock::now();
  // The probes start the wide discs' hair off the surface, as the wide discs' (the same discs as
  // those probed to r_max and cut; a disc's own hair, 1e-3 of its radius, would change the
  // estimate rather than the speed: docs/performance.md, Tried and not kept).
  // A representative's disc is its wide disc cut to its radius, which probing it to that radius
  // from the same hair finds bit for bit (clamp_clips); only the other vertices are probed. On the
  // 254k-vertex Sponza the representatives are 13% of the vertices; on a mesh coarser than the
  // pilot's spacing, all of them.
  DiscClips clips;
  if (probed && !wide_ids.empty()) {
    std::vector<uint8_t> is_rep(mesh.size(), 0);
    for (const uint32_t v : wide_ids) is_rep[v] = 1;
    std::vector<uint32_t> rest;
    std::vector<float> r_rest, r_reps(wide_ids.size());
    for (size_t k = 0; k < wide_ids.size(); ++k) r_reps[k] = r[wide_ids[k]];
    for (uint32_t v = 0; v < mesh.size(); ++v)
      if (!is_rep[v]) rest.push_back(v), r_rest.push_back(r[v]);
    const DiscClips reps = clamp_clips(wide_kept, r_reps);
    wide_kept = DiscClips{};
    const DiscClips others = rest.empty() ? DiscClips{} : discs(std::move(r_rest), &rest, r_max);
    clips = merge_clips(mesh.size(), {{&reps, &wide_ids}, {&others, &rest}});
  } else {
    wide_kept = DiscClips{};
    clips = discs(std::move(r), nullptr, r_max);
  }
  st.clip_seconds = since(t0) + wide_seconds;
  return clips;
}

// The estimator of a solve and what it runs on.
struct EstimatorSetup {
  std::unique_ptr<Estimator> backend;  // tpde only
  std::unique_ptr<PassEstimator> pass;
  DiscEstimator* disc = nullptr;  // tpde: pass, as what it is (the memory plan reads its frames)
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
  // records alone need (the plan, made with these frames, may add more), counted without this
  // process's resident memory so that every rank sizes the same frames (frame_passes).
  (void)least_passes(o, pilot.segments_per_photon);  // refuses what cannot fit, before the setup's work
  const uint64_t passes = frame_passes(o, pilot.segments_per_photon);
  const double rays = std::min(1e15, pilot.segments_per_photon * double(ceil_div(o.photons, passes)));
  auto disc = std::make_unique<DiscEstimator>(*e.backend, mesh, std::move(clips), scene.face_normals(),
                                              disc_setup(o, r, scene.radius, st.channels, size_t(rays)));
  e.disc = disc.get();
  st.tile_size = disc->tiles().tile_size;
  e.pass = std::move(disc);
  return e;
}

// Stage: the number of passes (--passes, raised when one pass would not fit --memory or, without
// it, 1 GiB or the machine; what cannot fit is refused before any work).
MemoryPlan plan_passes(const EstimatorSetup& est, const Pilot& pilot, const Options& o, const SampleMesh& mesh,
                       uint64_t pyramids, size_t groups, Stats& st, const Logger& log) {
  PlanInputs in;
  in.groups = groups;
  in.vertices = mesh.size();
  in.triangles = mesh.tris.size();
  in.pilot = &pilot.segs;
  in.pilot_photons = pilot.photons;
  if (est.disc) {
    in.disc = est.disc;
    in.opencl = est.backend->name() != "cpu";
  }
  const MemoryPlan plan = plan_memory(o, in);
  check_texture_room(o, pyramids);
  st.memory_passes = plan.passes;
  if (log && plan.passes != o.passes) {
    char b[32];
    std::snprintf(b, sizeof b, "%.0f MB", double(plan.budget) / 1e6);
    log(std::to_string(plan.passes) + " passes to stay within " + (o.memory ? "--memory " : "") + b);
  }
  return plan;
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

// Stage: E at every vertex, both sides, per channel (sum * power / disc area, segments carrying
// power in units of `power` W, or the local-linear fit at a clipped disc), with its standard error
// (side_stderr; photons: the N independent terms of the sums; Sobol photons in `replicates`
// independently scrambled passes, 0 for independent photons: scaled by their spread,
// replicate_error.h; a side nothing crossed: unseen_weight), plus the direct light of the shadow rays where there are
// any (their error and the discs' are independent). Also after each round, for the error reached.
// A light group's (`group_rings`: the mesh's two_rings, computed once for all groups) leaves the
// smoothing bias out: it is the total's alone.
void set_irradiance(const VertexSums& sums, const DiscSides& sides, double power, uint64_t photons, uint64_t replicates,
                    const DirectSides* direct, Solution& sol, const VertexRings* group_rings = nullptr) {
  const size_t nv = sums.size();
  for (auto* q : {&sol.irradiance, &sol.irradiance_back, &sol.irradiance_stderr, &sol.irradiance_stderr_back})
    q->resize(nv);
  const double n = double(std::max<uint64_t>(photons, 1));
  // The neighbourhoods both the spread and the bias read.
  const VertexRings own_rings = group_rings ? VertexRings{} : two_rings(sol.mesh);
  const VertexRings& rings = group_rings ? *group_rings : own_rings;
  const SpreadFactors spread = replicates ? spread_factors(sums, rings, replicates, photons) : SpreadFactors{};
  const std::array<double, 3> unseen = unseen_weight(sums);
  tbb::parallel_for(size_t(0), nv, [&](size_t v) {  // each vertex its own
    vertex_irradiance(sums, sides, v, power, sol.irradiance[v], sol.irradiance_back[v]);
    vertex_stderr(sums, sides, v, power, n, sol.irradiance_stderr[v], sol.irradiance_stderr_back[v]);
    if (replicates)
      for (int c = 0; c < 3; ++c)
        sol.irradiance_stderr[v][c] *= spread.front[v], sol.irradiance_stderr_back[v][c] *= spread.back[v];
    unseen_stderr(sums, sides, v, power, unseen, sol.irradiance_stderr[v], sol.irradiance_stderr_back[v],
                  !sol.two_sided.empty() && sol.two_sided[v]);
  });
  // The discs smooth only what they carry: the shadow rays' direct light is read at the vertex
  // itself, so the bias is the curvature of the discs' part alone.
  if (!group_rings) {
    SideBias bias = smoothing_bias(sol.mesh, rings, sides.radius, sol.two_sided, sol.irradiance, sol.irradiance_back,
                                   sol.irradiance_stderr, sol.irradiance_stderr_back);
    sol.irradiance_bias = std::move(bias.front), sol.irradiance_bias_back = std::move(bias.back);
  }
  if (!direct) return;
  tbb::parallel_for(size_t(0), nv, [&](size_t v) {
    for (int c = 0; c < 3; ++c) {
      sol.irradiance[v][c] += direct->e[v][c];
      sol.irradiance_back[v][c] += direct->e_back[v][c];
      sol.irradiance_stderr[v][c] = std::hypot(sol.irradiance_stderr[v][c], direct->se[v][c]);
      sol.irradiance_stderr_back[v][c] = std::hypot(sol.irradiance_stderr_back[v][c], direct->se_back[v][c]);
    }
  });
  sol.irradiance_direct = direct->e, sol.irradiance_direct_back = direct->e_back;
}

// Stage: each light group's irradiance and standard error (set_irradiance on the group's sums and
// shadow rays, its given sides given from its own sums), into sol.groups; each group's sums are
// freed once read, so that the groups' solution arrays take their place.
void set_group_irradiance(const LightGroups& groups, std::vector<VertexSums>& gsums, const DiscSides& sides,
                          double power, uint64_t photons, uint64_t replicates, const DirectSides* direct,
                          Solution& sol) {
  sol.groups.resize(groups.size());
  const size_t nv = sol.mesh.size();
  Solution part;  // set_irradiance's scratch: the mesh lent to it
  part.two_sided = sol.two_sided;
  const VertexRings rings = two_rings(sol.mesh);
  for (size_t g = 0; g < groups.size(); ++g) {
    DirectSides d;
    if (direct) {
      for (auto* q : {&d.e, &d.e_back, &d.se, &d.se_back}) q->resize(nv);
      for (size_t v = 0; v < nv; ++v) {
        const size_t at = v * direct->groups + g;
        d.e[v] = direct->group_e[at], d.e_back[v] = direct->group_e_back[at];
        d.se[v] = direct->group_se[at], d.se_back[v] = direct->group_se_back[at];
      }
    }
    part.mesh = std::move(sol.mesh);
    if (sides.given.empty())
      set_irradiance(gsums[g], sides, power, photons, replicates, direct ? &d : nullptr, part, &rings);
    else
      set_irradiance(gsums[g], given_from_sums(sides, gsums[g], power, double(std::max<uint64_t>(photons, 1))), power,
                     photons, replicates, direct ? &d : nullptr, part, &rings);
    sol.mesh = std::move(part.mesh);
    gsums[g] = VertexSums();
    Solution::Group& G = sol.groups[g];
    G.name = groups.names()[g];
    G.irradiance = std::move(part.irradiance), G.irradiance_back = std::move(part.irradiance_back);
    G.irradiance_stderr = std::move(part.irradiance_stderr);
    G.irradiance_stderr_back = std::move(part.irradiance_stderr_back);
  }
}

// The RMS relative error that more photons cannot lower, over the sides error_summary counts: the
// discs' bias and the shadow rays' noise (`direct`, null without them).
double photon_free_error(const Solution& sol, const DirectSides* direct) {
  static const std::vector<std::array<double, 3>> none;
  return error_summary(sol, direct ? direct->se : none, direct ? direct->se_back : none).rms;
}

uint64_t crossings(const VertexSums& sums) {
  uint64_t n = 0;
  for (size_t v = 0; v < sums.size(); ++v) n += sums.front[v].hits + sums.back[v].hits;
  return n;
}

// Whether an error over `sides` counted sides is measured (solution.h): kMinCrossings a side, or
// none where the discs' part is known exactly (`discs_exact`).
bool error_measured(uint64_t sides, uint64_t crossings, bool discs_exact) {
  return sides > 0 && (discs_exact || crossings >= kMinCrossings * sides);
}

std::string percent(double f) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g%%", 100 * f);
  return b;
}

// Stage: B = pi Le + rho E, on both sides, rho from Kd or the texture around the vertex (E from
// set_irradiance). Emitters emit along the counter-clockwise normal of their faces (or both ways
// with two_sided_emitters): pi Le goes to the side whose normal agrees with that of the vertex's
// faces.
void finish(const Scene& scene, const Options& o, const VertexSums& sums, DiscSides sides, const LightGroups* groups,
            Solution& sol) {
  const SampleMesh& m = sol.mesh;
  const size_t nv = m.size();
  for (auto* q : {&sol.radiosity, &sol.radiosity_back}) q->resize(nv);
  sol.hits.resize(sums.size()), sol.hits_back.resize(sums.size());
  for (size_t v = 0; v < sums.size(); ++v) sol.hits[v] = sums.front[v].hits, sol.hits_back[v] = sums.back[v].hits;
  for (const auto* f : {&sides.fit, &sides.fit_back})
    for (const auto& row : *f) sol.stats.fitted_vertices += row[0] > 0;
  // Clipped sides the fit left to the plain estimate (a free region too small or too irregular
  // for a well-conditioned fit: moment_fit.h).
  if (!sides.fit.empty())
    for (size_t v = 0; v < nv; ++v) {
      if (sides.is_given(v)) continue;
      const float whole = float(M_PI) * sides.radius[v] * sides.radius[v];
      sol.stats.fit_fallbacks += sides.area[v] < 0.999f * whole && sides.fit[v][0] <= 0;
      if (!sol.two_sided.empty() && sol.two_sided[v])
        sol.stats.fit_fallbacks += sides.area_back[v] < 0.999f * whole && sides.fit_back[v][0] <= 0;
    }
  const std::vector<float3> fn = m.winding_normals();
  const auto t0 = Clock::now();
  const std::vector<std::array<float, 3>> rho = vertex_reflectance(scene, m);
  sol.stats.reflectance_seconds = since(t0);
  for (size_t v = 0; v < nv; ++v) {
    const Material& mat = scene.materials[m.material[v]];
    const bool front_emits = o.two_sided_emitters || dot(fn[v], m.nrm[v]) >= 0.f;
    const bool back_emits = o.two_sided_emitters || dot(fn[v], m.nrm[v]) < 0.f;
    for (int c = 0; c < 3; ++c) {
      sol.radiosity[v][c] = (front_emits ? M_PI * mat.ke[c] : 0.0) + rho[v][c] * sol.irradiance[v][c];
      sol.radiosity_back[v][c] = (back_emits ? M_PI * mat.ke[c] : 0.0) + rho[v][c] * sol.irradiance_back[v][c];
    }
    // Each group's: its own emitters' pi Le, and rho times its irradiance.
    const uint16_t own = groups ? groups->of_surface(m.mesh[v], m.material[v]) : LightGroups::kNone;
    for (size_t g = 0; g < sol.groups.size(); ++g) {
      Solution::Group& G = sol.groups[g];
      G.radiosity.resize(nv), G.radiosity_back.resize(nv);
      const bool mine = own == g;
      for (int c = 0; c < 3; ++c) {
        G.radiosity[v][c] = (mine && front_emits ? M_PI * mat.ke[c] : 0.0) + rho[v][c] * G.irradiance[v][c];
        G.radiosity_back[v][c] = (mine && back_emits ? M_PI * mat.ke[c] : 0.0) + rho[v][c] * G.irradiance_back[v][c];
      }
    }
  }
  sol.disc_radius = std::move(sides.radius);
  sol.disc_area = std::move(sides.area);
  sol.disc_area_back = std::move(sides.area_back);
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
  // Sobol photons in independently scrambled passes, for their error bars (replicate_error.h).
  if (scrambled_passes(o)) o.passes = std::max(o.passes, std::min(o.replicates, o.photons));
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
  if (o.sh && o.estimator == EstimatorKind::PhotonMap)
    throw OptionError("sh", "the spherical harmonics come from the discs' crossings: --estimator photonmap has none");
  std::unique_ptr<LightGroups> groups;
  if (!o.groups.empty()) {
    // The fit's value is clamped at 0 per side, which is not linear: the groups would not add up.
    if (o.moment_fit)
      throw OptionError("groups", "light groups do not work with --moment-fit (its clamp at 0 is not linear)");
    try {
      groups = std::make_unique<LightGroups>(scene, distant_lights(o), o.groups);
    } catch (const std::invalid_argument& e) {
      throw OptionError("groups", e.what());
    }
    tracer->set_groups(groups.get());
    for (const std::string& name : groups->names()) st.light_groups.push_back(name);
  }
  st.embree_seconds = since(t0);
  const auto t_pilot = Clock::now();
  Pilot pilot = trace_pilot(*tracer, sol.mesh, o, st);
  st.pilot_seconds = since(t_pilot);
  check_cancel(o.monitor);
  sol.two_sided = pilot.two_sided;
  // The estimator's setup can take seconds (crease probes on a large scene, PoCL compiling the
  // kernels with an empty cache): say so before it starts.
  if (log && o.estimator == EstimatorKind::Tpde)
    log(std::string("preparing the estimator: crease probes, bucket frames") +
        (o.device.kind == DeviceSpec::Kind::Cpu ||
                 (o.device.kind == DeviceSpec::Kind::Auto && !choose_auto_device().opencl)
             ? ""
             : ", OpenCL kernels (compiled on first use, then cached)"));
  EstimatorSetup est = make_pass_estimator(scene, sol.mesh, *tracer, o, pilot, st);
  st.device = est.pass->name();
  if (log)
    log("device: " + st.device +
        (o.device.kind == DeviceSpec::Kind::Auto && o.estimator == EstimatorKind::Tpde
             ? " (" + choose_auto_device().why + ")"
             : std::string()));
  st.build_seconds += since(t0);
  check_cancel(o.monitor);

  uint64_t pyramids = 0;  // the mip pyramids vertex_reflectance builds, of the textures the mesh uses
  const std::vector<uint8_t> used = used_textures(scene, sol.mesh);
  for (size_t t = 0; t < used.size(); ++t)
    if (used[t]) pyramids += TextureMips::bytes(scene.textures[t].width, scene.textures[t].height);
  MemoryPlan plan = plan_passes(est, pilot, o, sol.mesh, pyramids, groups ? groups->size() : 0, st, log);
  // The ranks run rank 0's plan (each measures its own resident memory; they must split alike).
  plan.passes = std::max<uint64_t>(split.agree(plan.passes), uint64_t(split.size()));
  Segments().swap(pilot.segs);
  // Rounds of o.photons each until the stop rule says so (one round without a target or limit).
  VertexSums sums(sol.mesh.size(), o.sh);
  std::vector<VertexSums> gsums(groups ? groups->size() : 0, VertexSums(sol.mesh.size()));
  std::vector<VertexSums>* group_sums = groups ? &gsums : nullptr;
  TracedPass segs;
  segs.segs.reserve(plan.segments_per_pass);  // address space only until written: no growth by copying
  PassCounters pc;
  RoundStop stop(o);
  ErrorFloor error_floor;
  DiscSides sides;
  sides.append(*est.pass, o.moment_fit);
  // The direct light by shadow rays, before the rounds so that their error includes it (rank 0
  // alone, which holds the run's sums).
  std::unique_ptr<DirectLight> direct;
  DirectSides direct_sides;
  const bool discs_exact = discs_carry_nothing(scene, o);  // their part is exactly 0
  if (o.direct == Direct::Rays && split.rank() == 0) {
    const auto t_direct = Clock::now();
    direct = std::make_unique<DirectLight>(scene, distant_lights(o), o.two_sided_emitters, o.seed,
                                           DirectSampling::for_target(o.direct_samples, o.target_error),
                                           float(o.crease_degrees));
    direct->set_groups(groups.get());
    direct->set_directions(o.sh);
    if (log) log("direct light: shadow rays at " + std::to_string(sol.mesh.size()) + " vertices");
    direct_sides = direct->estimate(sol.mesh, 0, sol.two_sided, {o.progress, o.monitor});
    st.direct_seconds += since(t_direct);
  }
  check_cancel(o.monitor);
  const DirectSides* dsides = direct ? &direct_sides : nullptr;
  const double unit_power = tracer->power_scale() * double(power_unit(o.photons));
  // The independently scrambled passes so far (Sobol photons; 0: independent photons).
  auto replicates = [&] { return scrambled_passes(o) ? st.passes : uint64_t(0); };
  // The progress lines' whole-run time left: the passes (their count unknown in rounds), then the
  // refinement; over however the solve ends.
  struct EtaSteps {
    EtaSteps(uint64_t passes, bool refines) { run_eta().begin(passes, refines); }
    ~EtaSteps() { run_eta().end(); }
  } eta_steps(in_rounds(o) ? 0 : plan.passes, o.refine == Refine::Auto && split.rank() == 0);
  for (uint64_t round = 0;; ++round) {
    const auto t_round = Clock::now();
    run_passes(*tracer, *est.pass, o, plan.passes, round, sums, group_sums, segs, pc, sol, split, log);
    if (!in_rounds(o)) break;
    // Rank 0 alone holds the run's sums: it decides whether to stop, and the others follow.
    if (split.rank() != 0) {
      const bool done = split.agree(0) != 0;
      stop.follow(round, done);
      if (done) break;
      continue;
    }
    // The rounds judge the error the solution reports (error_summary), the shadow rays' included.
    set_irradiance(sums, sides, unit_power / double(st.photons), st.photons, replicates(), dsides, sol);
    const ErrorSummary round_error = error_summary(sol);
    // What more photons cannot lower: at the target or above it, the rounds cannot meet it.
    if (o.target_error > 0) st.error_floor = photon_free_error(sol, dsides);
    // No target is met on an error not measured (solution.h), nor where no side is lit: the rounds
    // go on (to the time limit or the index space).
    const bool measurable = error_measured(round_error.sides, crossings(sums), discs_exact);
    const bool met = measurable && round_error.meets(o.target_error);
    st.round_error = measurable ? round_error.rms : 0.0;
    if (log) {
      std::string line =
          "round " + std::to_string(round + 1) + ": " + std::to_string(st.photons) + " photons, " +
          (measurable ? "relative error " + percent(st.round_error) : "too few disc crossings to measure the error");
      if (round_error.outliers) line += ", outliers " + percent(round_error.outlier_area) + " of the area";
      log(line);
    }
    // The floor's bias part is read from the discs too: judged only where their error is measured.
    const bool floor = measurable && error_floor.holds(st.photons, st.error_floor, o.target_error);
    if (split.agree(stop.done(round, met, floor, since(t_round), since(t_start)) ? 1 : 0)) break;
  }
  split.gather_seconds(st);
  st.rounds = stop.rounds(), st.stopped_by = stop.reason();
  st.convex_meshes = tracer->convex_meshes();
  check_leak(*tracer, sol);
  st.device_bytes = est.pass->device_bytes();
  const double power = unit_power / double(st.photons);
  // The buckets' arrays go on to the refinement's rounds, whose first would otherwise fault the
  // same memory in again; the tiles and the device go before the solution is built.
  const bool refines = o.refine == Refine::Auto && est.backend && split.rank() == 0;
  BucketStorage storage;
  if (est.disc && refines) storage = est.disc->take_storage();
  est.disc = nullptr;
  est.pass.reset();
  if (refines) {
    // `segs` holds the last pass this rank traced, of the last round: the refinement reuses it.
    uint64_t last = plan.passes - 1;
    while (last > 0 && !split.runs(last)) --last;
    const uint64_t held = (st.rounds - 1) * plan.passes + last;
    std::unique_ptr<ContactFinder> contacts;
    if (o.contact_split) contacts = std::make_unique<ContactFinder>(scene, float(o.crease_degrees));
    SolveState state{pilot.back_hits,
                     scene_radius_rule(scene, o),
                     pilot.segments_per_photon,
                     plan,
                     st.rounds,
                     segs,
                     held,
                     std::move(storage),
                     sums,
                     group_sums,
                     sides,
                     power,
                     direct.get(),
                     direct_sides};
    refine_adaptively(scene, o, *tracer, *est.backend, state, contacts.get(), sol, log);
  }
  check_cancel(o.monitor);
  Segments().swap(segs.segs);
  est.backend.reset();
  tracer.reset();
  if (direct) {
    st.direct_rays = direct->rays();
    for (size_t v = 0; v < direct_sides.size(); ++v)
      st.direct_samples += direct_sides.samples[v] + direct_sides.samples_back[v];
  }
  count_passes(pc, sums, st);  // after the refinement: its vertices' crossings count too
  set_irradiance(sums, sides, power, st.photons, replicates(), dsides, sol);
  if (o.sh) set_directional(sums, sides, dsides, sol);
  if (groups) set_group_irradiance(*groups, gsums, sides, power, st.photons, replicates(), dsides, sol);
  std::vector<VertexSums>().swap(gsums);
  finish(scene, o, sums, std::move(sides), groups.get(), sol);
  const ErrorSummary es = error_summary(sol);
  st.error_sides = es.sides;
  st.error_measured = error_measured(es.sides, crossings(sums), discs_exact);
  st.error_rms = es.rms, st.error_p50 = es.p50, st.error_p90 = es.p90, st.error_p99 = es.p99, st.error_max = es.max;
  st.error_noise = es.rms_noise, st.error_bias = es.rms_bias;
  st.error_outliers = es.outliers, st.error_outlier_area = es.outlier_area;
  for (const ErrorOutliers& e : es.outlier_meshes)
    st.error_outlier_meshes.push_back(
        {e.mesh < scene.meshes.size() ? scene.meshes[e.mesh].name : std::string(), e.sides, e.area});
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
  check_cancel(o.monitor);
  Solution sol = solve_points(scene, o, std::move(mesh), log, ranks);
  sol.stats.contact_vertices += st.contact_vertices;
  sol.stats.duplicate_faces = st.duplicate_faces;
  if (st.duplicate_faces)
    sol.warnings.push_back(std::to_string(st.duplicate_faces) + " face" +
                           (st.duplicate_faces == 1 ? " repeats" : "s repeat") +
                           " another face's corners in the same mesh: the result mesh keeps one of each");
  sol.stats.contact_seconds += st.contact_seconds;
  sol.stats.total_seconds += st.contact_seconds;
  return sol;
}

Solution solve_on(const Scene& scene, const Options& o, SampleMesh points, const Logger& log, Ranks* ranks) {
  return solve_points(scene, o, std::move(points), log, ranks);
}

}  // namespace tpde
