// tpde-bench-estimate: times the estimation back ends on the same traced photons, through the
// solve's own pass estimator (DiscEstimator: buckets, pairing, back end). Prints, per device, the
// best-of-N build and estimate seconds, candidates/s, hits/s and the efficiency. The first pass of
// each device is a warm-up (PoCL compiles its work-group function then).
#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>

#include <tpde/load.h>
#include <tpde/solution.h>
#include "estimate/disc_clip.h"
#include "estimate/disc_estimator.h"
#include "trace/tracer.h"

using namespace tpde;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  CLI::App app{"Times CPU and OpenCL estimation on the same rays", "tpde-bench-estimate"};
  std::string scene_path;
  std::vector<std::string> devices{"cpu", "pocl"};
  uint64_t photons = 1000000;
  float radius = 0, max_edge = 0;
  int repeat = 3, patches = 0, tile = 64;
  std::string pretest = "exact";
  app.add_option("scene", scene_path)->required();
  app.add_option("--photons", photons)->capture_default_str();
  app.add_option("--radius", radius, "default: tpde-cl's default for the photon count");
  app.add_option("--max-edge", max_edge, "refine the sample mesh");
  app.add_option("--devices", devices, "comma-separated back ends")->delimiter(',')->capture_default_str();
  app.add_option("--repeat", repeat)->capture_default_str();
  app.add_option("--patches", patches);
  int slabs = 0;
  app.add_option("--slabs", slabs);
  app.add_option("--tile-size", tile)->capture_default_str();
  app.add_option("--pretest", pretest, "exact or plucker (tpde-cl --pretest)")
      ->capture_default_str()
      ->check(CLI::IsMember({"exact", "plucker"}));
  CLI11_PARSE(app, argc, argv);

  LoadResult lr = load_obj(scene_path);
  const Scene& s = lr.scene;
  const float r = radius > 0 ? radius : default_radius(s, photons);
  SampleMesh m = build_sample_mesh(s);
  if (max_edge > 0) refine_max_edge(m, max_edge);
  Tracer tracer(s);
  TraceConfig tc;
  tc.count = tc.total_photons = photons;
  Segments segs;
  auto t0 = Clock::now();
  tracer.trace(tc, segs);
  const double trace_s = std::chrono::duration<double>(Clock::now() - t0).count();
  t0 = Clock::now();
  const DiscClips clips = compute_disc_clips(tracer, m, r, 30.f);
  const double clips_s = std::chrono::duration<double>(Clock::now() - t0).count();
  Options o;
  o.patches_per_face = patches;
  o.slabs = slabs;
  o.tile_size = tile;
  o.plucker = pretest == "plucker";
  const DiscSetup ds = disc_setup(o, r, s.radius, 3, segs.size());  // as the solve sizes one pass
  const std::vector<float3> normals = s.face_normals();
  bool described = false;
  for (const std::string& dev : devices) {
    auto backend = make_estimator(DeviceSpec::parse(dev));
    DiscEstimator est(*backend, m, clips, normals, ds);
    double best = 1e30, build = 1e30;
    VertexSums sums(m.size());
    for (int k = 0; k <= repeat; ++k) {  // run 0 warms up (PoCL compiles its work-group function then)
      sums = VertexSums(m.size());
      PassCounters pc;
      est.add_pass(segs, sums, pc, "", {});
      if (k > 0) best = std::min(best, pc.estimate_seconds), build = std::min(build, pc.build_seconds());
    }
    if (!described) {
      std::printf(
          "# scene %s: %zu vertices, %zu segments (%zu binned copies), r = %g, patches/face %d, slabs %d, "
          "tile %d, %zu entries; trace %.3f s (%.2f M segments/s), disc clips %.3f s (%zu clipped)\n",
          scene_path.c_str(), m.size(), segs.size(), est.buckets().ray_count(), r, est.buckets().patches_per_face,
          est.buckets().slabs, tile, est.tiles().entries.size(), trace_s, segs.size() / trace_s * 1e-6, clips_s,
          clips.clipped());
      std::printf("%-60s %10s %10s %14s %12s %10s %12s %10s\n", "device", "build_s", "estimate_s", "candidates/s",
                  "hits/s", "efficiency", "candidates", "hits");
      described = true;
    }
    uint64_t cand = 0, hits = 0;
    for (size_t v = 0; v < sums.size(); ++v) cand += sums.cand[v], hits += sums.front[v].hits;
    std::printf("%-60s %10.3f %10.3f %14.3e %12.3e %10.4f %12llu %10llu\n", backend->name().c_str(), build, best,
                cand / best, hits / best, double(hits) / double(cand), (unsigned long long)cand,
                (unsigned long long)hits);
  }
  return 0;
}
