// Runs the passes of a solution and gathers the statistics.
#include "pipeline.h"

#include <cfloat>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "buckets.h"
#include "disc_clip.h"
#include "estimate_vertex.h"
#include "estimator.h"
#include "photon_map.h"
#include "progress.h"
#include "tracer.h"

namespace tpde {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Host bytes a traced segment costs while its pass is alive: the record, the bucketed copy (three
// float4 and the power channels) and the bucket build's per-ray scratch (patch, two plane
// coordinates, cell, slot).
constexpr double bytes_per_ray(int channels) { return sizeof(Segment) + 3 * 16 + 4 * channels + 5 * 4; }

// A scene whose every reflectance and emission is grey carries one power channel: its photons'
// three channels stay equal through every bounce (survival and reflection scale them alike).
bool all_grey(const Scene& s) {
  for (const Material& m : s.materials)
    if (m.kd[0] != m.kd[1] || m.kd[0] != m.kd[2] || m.ke[0] != m.ke[1] || m.ke[0] != m.ke[2]) return false;
  return true;
}

std::string pass_label(const char* phase, int pass, int passes) {
  return passes > 1 ? std::string(phase) + " " + std::to_string(pass + 1) + "/" + std::to_string(passes) : phase;
}

}  // namespace

nlohmann::json Stats::to_json() const {
  return {{"device", device},
          {"photons", photons},
          {"segments", segments},
          {"vertices", vertices},
          {"triangles", triangles},
          {"bytes_per_segment", sizeof(Segment)},
          {"passes", passes},
          {"memory_passes", memory_passes},
          {"radius", radius},
          {"plane_tolerance", eps},
          {"patches_per_face", patches_per_face},
          {"slabs", slabs},
          {"channels", channels},
          {"binned_rays", binned_rays},
          {"convex_meshes", convex_meshes},
          {"second_hits_skipped", second_hits_skipped},
          {"capped_photons", capped_photons},
          {"escaped_segments", escaped_segments},
          {"trace_seconds", trace_seconds},
          {"build_seconds", build_seconds},
          {"estimate_seconds", estimate_seconds},
          {"total_seconds", total_seconds},
          {"candidates", candidates},
          {"hits", hits},
          {"boundary_corrected_hits", boundary_corrected},
          {"efficiency", candidates ? double(hits) / double(candidates) : 0.0},
          {"bucket_bytes", bucket_bytes},
          {"device_bytes", device_bytes},
          {"corrections", corrections},
          {"clipped_vertices", clipped_vertices}};
}

// The radius rule fitted by bench/sweep.sh (bench/plot_sweep.py; README "Choosing the radius"):
// r / R = 0.038 (N / 1e6)^(-1/6). Bias grows as r^2 and noise as 1 / (r sqrt(N)), so the squared
// error is least at r ~ N^(-1/6); the constant is the fit to the best radii of the exact scenes
// with a bias term (light over a floor, low occluder).
float default_radius(const Scene& s, uint64_t photons) {
  return float(0.038 * double(s.radius) * std::pow(double(std::max<uint64_t>(photons, 1)) / 1e6, -1.0 / 6.0));
}

std::vector<float3> triangle_normals(const Scene& s) {
  std::vector<float3> n(s.triangles.size());
  for (uint32_t i = 0; i < n.size(); ++i) n[i] = s.face_normal(i);
  return n;
}

std::string resolve_device(const std::string& spec) {
  if (spec == "auto") return pocl_available() ? "pocl" : "cpu";
  return spec;
}

Solution solve(const Scene& scene, const Options& o, const Logger& log) {
  const auto t_start = Clock::now();
  if (o.photons == 0) throw std::invalid_argument("--photons must be positive");
  if (!(o.radius >= 0.f) || !std::isfinite(o.radius)) throw std::invalid_argument("--radius must be positive");
  if (o.passes < 1 || uint64_t(o.passes) > o.photons) throw std::invalid_argument("--passes must be between 1 and --photons");
  Solution sol;
  Stats& st = sol.stats;
  const float r = o.radius > 0.f ? o.radius : default_radius(scene, o.photons);
  const float eps = std::max(1e-3f * r, 64.f * FLT_EPSILON * scene.radius);
  st.radius = r;
  st.eps = eps;
  st.channels = o.grey_one_channel && all_grey(scene) ? 1 : 3;

  sol.mesh = build_sample_mesh(scene, o.crease_degrees);
  if (o.max_edge > 0.f) refine_max_edge(sol.mesh, o.max_edge);
  const size_t nv = sol.mesh.size();
  st.vertices = nv;
  st.triangles = sol.mesh.tris.size();

  if (o.estimator != "tpde" && o.estimator != "photonmap")
    throw std::invalid_argument("--estimator: expected tpde or photonmap, got '" + o.estimator + "'");
  const bool photonmap = o.estimator == "photonmap";
  const std::string dev = photonmap ? "cpu" : resolve_device(o.device);
  std::unique_ptr<Estimator> est = dev == "cpu" ? make_cpu_estimator() : make_cl_estimator(dev, o.memory);
  st.device = photonmap ? "cpu (photon map)" : est->name();
  if (log) log("device: " + st.device);

  auto t0 = Clock::now();
  Tracer tracer(scene);
  tracer.set_skip_convex_second_hits(o.skip_convex_second_hits);
  const DiscClips clips = o.crease_fix && !photonmap ? compute_disc_clips(tracer, sol.mesh, r, o.crease_degrees)
                                                     : whole_discs(sol.mesh, r);
  st.clipped_vertices = clips.clipped;
  Tiles tiles = make_tiles(sol.mesh, uint32_t(o.tile_size), clips);
  const std::vector<float3> tri_normals = triangle_normals(scene);
  const uint32_t flags = (o.concave_fix ? TP_CONCAVE_FIX : 0u) | (o.boundary_fix ? TP_BOUNDARY_FIX : 0u);
  for (const char* name : {o.concave_fix ? "concave" : "", o.boundary_fix ? "boundary" : "", o.crease_fix ? "crease" : ""})
    if (*name) st.corrections += (st.corrections.empty() ? "" : ",") + std::string(name);
  if (st.corrections.empty() || photonmap) st.corrections = "none";
  st.build_seconds += since(t0);

  // --memory: choose the passes so that one pass's rays fit (a pilot of the first photons gives
  // the segments per photon), or refuse before any work.
  int passes = o.passes;
  if (o.memory > 0) {
    const uint64_t pilot_n = std::min<uint64_t>(o.photons, 4096);
    Segments pilot;
    TraceConfig pc;
    pc.seed = o.seed;
    pc.count = pc.total_photons = pilot_n;
    pc.max_bounces = o.max_bounces;
    tracer.trace(pc, pilot);
    const double per_photon = 1.25 * double(pilot.size()) / double(pilot_n) + 0.5;  // margin for the sample
    const uint64_t fixed = uint64_t(nv) * 96 + tiles.entries.capacity() * 16 + 64ull * 1024 * 1024;
    const double per_photon_bytes = per_photon * bytes_per_ray(st.channels);
    const uint64_t least = fixed + uint64_t(per_photon_bytes * 1024);
    if (o.memory <= least)
      throw std::invalid_argument("--memory " + std::to_string(o.memory) + " is too small for this scene: it needs " +
                                  std::to_string(least) + " bytes or more");
    const double per_pass = double(o.memory - fixed) / per_photon_bytes;
    passes = std::max(passes, int(std::min<double>(double(o.photons), std::ceil(double(o.photons) / per_pass))));
    st.memory_passes = passes;
    if (log && passes != o.passes) log("--memory: " + std::to_string(passes) + " passes");
  }

  std::vector<std::array<double, 3>> sum(nv, {0, 0, 0});
  sol.hits.assign(nv, 0);
  Segments segs;
  RayBuckets b;                 // reused from pass to pass, with the build's scratch
  BucketScratch bucket_scratch;
  EstimateOutput out;
  for (int pass = 0; pass < passes; ++pass) {
    TraceConfig tc;
    tc.seed = o.seed;
    tc.first_photon = o.photons * pass / passes;
    tc.count = o.photons * (pass + 1) / passes - tc.first_photon;
    tc.total_photons = o.photons;
    tc.max_bounces = o.max_bounces;
    segs.clear();
    t0 = Clock::now();
    TraceStats ts;
    {
      Progress prog(pass_label("tracing", pass, passes), tc.count, o.progress, "photons");
      ts = tracer.trace(tc, segs, &prog);
    }
    st.trace_seconds += since(t0);
    st.photons += ts.photons, st.segments += ts.segments;
    st.capped_photons += ts.capped, st.escaped_segments += ts.escaped;
    st.second_hits_skipped += ts.convex_first_hits;
    if (pass == 0 && ts.photons > 0 && ts.lost == ts.photons)
      sol.warnings.push_back("every photon left the scene on its first segment: do the emitters face away from all "
                             "geometry? (Ke is emitted along the counter-clockwise normal)");

    if (photonmap) {
      PhotonMapResult pm = photon_map_estimate(segs, sol.mesh, r);
      st.build_seconds += pm.build_seconds;
      st.estimate_seconds += pm.query_seconds;
      for (size_t v = 0; v < nv; ++v) {
        for (int c = 0; c < 3; ++c) sum[v][c] += pm.sum[v][c];
        sol.hits[v] += pm.hits[v];
        st.hits += pm.hits[v];
        st.candidates += pm.cand[v];
      }
      continue;
    }
    t0 = Clock::now();
    BucketParams bp;
    bp.radius = r;
    bp.scene_radius = scene.radius;
    bp.patches_per_face = o.patches_per_face;
    bp.slabs = o.slabs;
    bp.channels = st.channels;
    build_buckets(segs, tri_normals, bp, b, bucket_scratch);
    pair_tiles(tiles, b, r);
    st.build_seconds += since(t0);
    st.patches_per_face = b.patches_per_face;
    st.slabs = b.slabs;
    st.binned_rays += b.ray_count();
    st.bucket_bytes = std::max<uint64_t>(st.bucket_bytes, b.bytes());

    t0 = Clock::now();
    {
      Progress prog(pass_label("estimating", pass, passes), tiles.tile_count(), o.progress, "tiles");
      EstimateParams ep{r, eps, o.plucker, flags, &prog};
      est->estimate(tiles, b, ep, out);
    }
    st.estimate_seconds += since(t0);
    for (size_t i = 0; i < nv; ++i) {
      const uint32_t v = tiles.order[i];
      sum[v][0] += out.sum[i].x, sum[v][1] += out.sum[i].y, sum[v][2] += out.sum[i].z;
      sol.hits[v] += out.hits[i];
      st.hits += out.hits[i];
      st.candidates += out.cand[i];
      st.boundary_corrected += out.corrected[i];
    }
    if (log && passes > 1)
      log("pass " + std::to_string(pass + 1) + "/" + std::to_string(passes) + ": " +
          std::to_string(ts.segments) + " segments");
  }
  st.passes = passes;
  st.convex_meshes = tracer.convex_meshes();
  st.device_bytes = est->device_bytes();

  sol.irradiance.resize(nv);
  sol.radiosity.resize(nv);
  sol.disc_area = clips.area;
  for (size_t v = 0; v < nv; ++v) {
    const Material& m = scene.materials[sol.mesh.material[v]];
    const double inv_area = 1.0 / double(clips.area[v]);
    for (int c = 0; c < 3; ++c) {
      sol.irradiance[v][c] = sum[v][c] * inv_area;
      sol.radiosity[v][c] = M_PI * m.ke[c] + m.kd[c] * sol.irradiance[v][c];
    }
  }
  st.total_seconds = since(t_start);
  return sol;
}

}  // namespace tpde
