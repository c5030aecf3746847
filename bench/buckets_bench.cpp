// tpde-bench-buckets: the bucket parameters against build and estimate time (issue #5). Traces a
// scene once, then for every (cell scale, tile size, patches per face, slabs) of the grid builds the buckets,
// pairs the tiles and runs the CPU estimator, one CSV row each. The row whose parameters are the
// ones build_buckets would choose (0 = chosen) is marked `auto`. bench/buckets.sh runs it.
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

namespace {
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Bucket parameters against build and estimate time; CSV on stdout", "tpde-bench-buckets"};
  std::string scene_path;
  std::vector<int> patches{0, 8, 12, 16, 24, 32, 48}, slabs{0, 1, 2, 3, 5, 8, 12}, tiles{64};
  std::vector<float> cell_scales{0.5f};
  uint64_t photons = 1000000;
  float radius = 0;
  app.add_option("scene", scene_path)->required();
  app.add_option("--photons", photons)->capture_default_str();
  app.add_option("--radius", radius, "default: tpde-cl's default for the photon count");
  app.add_option("--patches", patches, "patches per cube-face edge, comma-separated (0: chosen)")
      ->delimiter(',')->capture_default_str();
  app.add_option("--slabs", slabs, "depth slabs, comma-separated (0: chosen)")->delimiter(',')->capture_default_str();
  app.add_option("--tile-sizes", tiles, "vertices per tile, comma-separated")->delimiter(',')->capture_default_str();
  app.add_option("--cell-scales", cell_scales, "grid cell side / footprint radius, comma-separated")
      ->delimiter(',')->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  LoadResult lr = load_obj(scene_path);
  const Scene& s = lr.scene;
  const float r = radius > 0 ? radius : default_radius(s, photons);
  SampleMesh m = build_sample_mesh(s);
  Tracer tracer(s);
  TraceConfig tc;
  tc.count = tc.total_photons = photons;
  Segments segs;
  tracer.trace(tc, segs);
  const DiscClips clips = compute_disc_clips(tracer, m, r, 30.f);
  const std::vector<float3> normals = s.face_normals();
  const int auto_m = choose_patches_per_face(r, s.radius, segs.size()), auto_s = choose_slabs(r, s.radius);
  const float eps = std::max(1e-3f * r, 64.f * 1.1920929e-7f * s.radius);
  auto cpu = make_cpu_estimator();
  {  // warm-up: the first build faults in its pages and the first estimate its code
    BucketParams bp;
    bp.radius = r;
    bp.scene_radius = s.radius;
    RayBuckets b = build_buckets(segs, normals, bp);
    Tiles t = make_tiles(m, 64, clips);
    pair_tiles(t, b, r);
    EstimateOutput out;
    cpu->estimate(t, b, EstimateParams{r, eps, TP_CONCAVE_FIX | TP_BOUNDARY_FIX | TP_PLUCKER}, out);
  }
  std::printf("# %s: %zu vertices, %zu segments, r = %g, scene radius %g; chosen: %d patches/face, %d slabs\n",
              scene_path.c_str(), m.size(), segs.size(), r, s.radius, auto_m, auto_s);
  std::printf("patches,slabs,tile,cell_scale,auto,binned_rays,bucket_bytes,entries,buckets_s,pair_s,estimate_s,total_s,candidates,hits,efficiency\n");
  for (float cs : cell_scales)
  for (int tile : tiles)
    for (int pm : patches)
      for (int sl : slabs) {
        const int pm_eff = pm > 0 ? pm : auto_m, sl_eff = sl > 0 ? sl : auto_s;
        if ((pm == 0) != (sl == 0)) continue;  // the chosen pair, or an explicit grid point
        BucketParams bp;
        bp.radius = r;
        bp.scene_radius = s.radius;
        bp.patches_per_face = pm_eff;
        bp.slabs = sl_eff;
        bp.cell_scale = cs;
        auto t0 = Clock::now();
        RayBuckets b = build_buckets(segs, normals, bp);
        const double t_b = seconds_since(t0);
        t0 = Clock::now();
        Tiles t = make_tiles(m, uint32_t(tile), clips);
        pair_tiles(t, b, r);
        const double t_p = seconds_since(t0);
        EstimateOutput out;
        t0 = Clock::now();
        cpu->estimate(t, b, EstimateParams{r, eps, TP_CONCAVE_FIX | TP_BOUNDARY_FIX | TP_PLUCKER}, out);
        const double t_e = seconds_since(t0);
        uint64_t cand = 0, hits = 0;
        for (size_t i = 0; i < out.hits.size(); ++i) cand += out.cand[i], hits += out.hits[i];
        std::printf("%d,%d,%d,%g,%d,%zu,%zu,%zu,%.3f,%.3f,%.3f,%.3f,%llu,%llu,%.4f\n", pm_eff, sl_eff, tile, cs, pm == 0 ? 1 : 0,
                    b.ray_count(), b.bytes(), t.entries.size(), t_b, t_p, t_e, t_b + t_p + t_e,
                    (unsigned long long)cand, (unsigned long long)hits, double(hits) / double(std::max<uint64_t>(cand, 1)));
        std::fflush(stdout);
      }
  return 0;
}
