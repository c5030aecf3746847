// tpde-bench-estimate: times the estimation back ends on the same traced photons and buckets.
// Prints, per device, the best-of-N estimate seconds, candidates/s, hits/s and the efficiency.
// The first run of each device is a warm-up (PoCL compiles its work-group function then).
#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>

#include "estimate/buckets.h"
#include "estimate/disc_clip.h"
#include "estimate_vertex.h"
#include "estimate/estimator.h"
#include <tpde/load.h>
#include <tpde/solution.h>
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
  bool plucker = true;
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
  app.add_flag("!--no-plucker", plucker);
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
  double trace_s = std::chrono::duration<double>(Clock::now() - t0).count();
  t0 = Clock::now();
  BucketParams bp;
  bp.radius = r;
  bp.scene_radius = s.radius;
  bp.patches_per_face = patches;
  bp.slabs = slabs;
  auto lap = [t_prev = Clock::now()]() mutable {
    auto now = Clock::now();
    double d = std::chrono::duration<double>(now - t_prev).count();
    t_prev = now;
    return d;
  };
  RayBuckets b = build_buckets(segs, s.face_normals(), bp);
  const double t_buckets = lap();
  DiscClips clips = compute_disc_clips(tracer, m, r, 30.f);
  const double t_clips = lap();
  Tiles t = make_tiles(m, tile, clips);
  const uint32_t flags = TP_CONCAVE_FIX | TP_BOUNDARY_FIX;
  pair_tiles(t, b, r);
  const double t_pair = lap();
  std::printf("build: buckets %.3f s, disc clips %.3f s (%zu clipped), tiles and pairing %.3f s\n", t_buckets, t_clips,
              clips.clipped, t_pair);
  double build_s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("scene %s: %zu vertices, %zu segments (%zu binned copies), r = %g, patches/face %d, slabs %d, tile %d, %zu entries\n",
              scene_path.c_str(), m.size(), segs.size(), b.ray_count(), r, b.patches_per_face, b.slabs, tile, t.entries.size());
  std::printf("trace %.3f s (%.2f M segments/s), build %.3f s\n", trace_s, segs.size() / trace_s * 1e-6, build_s);
  std::printf("%-60s %10s %14s %12s %10s\n", "device", "estimate_s", "candidates/s", "hits/s", "efficiency");
  const float eps = std::max(1e-3f * r, 64.f * 1.1920929e-7f * s.radius);
  for (const std::string& dev : devices) {
    auto est = dev == "cpu" ? make_cpu_estimator() : make_cl_estimator(DeviceSpec::parse(dev));
    EstimateOutput out;
    double best = 1e30;
    for (int k = 0; k <= repeat; ++k) {
      auto a = Clock::now();
      est->estimate(t, b, EstimateParams{r, eps, flags | (plucker ? TP_PLUCKER : 0u)}, out);
      double dt = std::chrono::duration<double>(Clock::now() - a).count();
      if (k > 0) best = std::min(best, dt);  // run 0 warms up
    }
    uint64_t cand = 0, hits = 0;
    for (size_t i = 0; i < out.hits.size(); ++i) cand += out.cand[i], hits += out.hits[i];
    std::printf("%-60s %10.3f %14.3e %12.3e %10.4f\n", est->name().c_str(), best, cand / best, hits / best,
                double(hits) / double(cand));
  }
  return 0;
}
