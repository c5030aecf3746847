// tpde-bench-buckets: the bucket parameters against build and estimate time (issue #5). Traces a
// scene once, then for every (cell scale, cell aspect, tile size, patches per face, slabs) of the grid builds the
// buckets, pairs the tiles and runs the CPU estimator (one DiscEstimator pass), one CSV row each. The row whose
// parameters are the ones build_buckets would choose (0 = chosen) is marked `auto`. bench/buckets.sh runs it.
#include <CLI/CLI.hpp>
#include <cstdio>

#include <tpde/load.h>
#include <tpde/solution.h>

#include "estimate/disc_clip.h"
#include "estimate/disc_estimator.h"
#include "trace/tracer.h"

using namespace tpde;

int main(int argc, char** argv) {
  CLI::App app{"Bucket parameters against build and estimate time; CSV on stdout", "tpde-bench-buckets"};
  std::string scene_path;
  std::vector<int> patches{0, 3, 4, 5, 6, 8, 12, 16}, slabs{0, 1, 2, 3, 5, 8, 12}, tiles{64};
  std::vector<float> cell_scales{0.5f}, cell_aspects{0.f};
  uint64_t photons = 1000000;
  float radius = 0;
  app.add_option("scene", scene_path)->required();
  app.add_option("--photons", photons)->capture_default_str();
  app.add_option("--radius", radius, "default: tpde-cl's default for the photon count");
  app.add_option("--patches", patches, "patches per cube-face edge, comma-separated (0: chosen)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--slabs", slabs, "depth slabs, comma-separated (0: chosen)")->delimiter(',')->capture_default_str();
  app.add_option("--tile-sizes", tiles, "vertices per tile, comma-separated")->delimiter(',')->capture_default_str();
  app.add_option("--cell-scales", cell_scales, "grid cell width / footprint radius, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--cell-aspects", cell_aspects, "grid cell height / width, 1 or more, comma-separated (0: chosen)")
      ->delimiter(',')
      ->capture_default_str();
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
  const int auto_m = choose_patches_per_face(r, s.radius, segs.size()), auto_s = kDefaultSlabs;
  auto cpu = make_cpu_estimator();
  const Options defaults;
  {  // warm-up: the first build faults in its pages and the first estimate its code
    DiscEstimator est(*cpu, m, clips, normals, disc_setup(defaults, r, s.radius, 3, segs.size()));
    VertexSums sums(m.size());
    PassCounters pc;
    est.add_pass(segs, sums, pc, "", {});
  }
  std::printf("# %s: %zu vertices, %zu segments, r = %g, scene radius %g; chosen: %d patches/face, %d slabs\n",
              scene_path.c_str(), m.size(), segs.size(), r, s.radius, auto_m, auto_s);
  std::printf(
      "patches,slabs,tile,cell_scale,cell_aspect,auto,binned_rays,bucket_bytes,entries,buckets_s,pair_s,estimate_s,"
      "total_s,candidates,hits,efficiency\n");
  for (float cs : cell_scales)
    for (float ca : cell_aspects)
      for (int tile : tiles)
        for (int pm : patches)
          for (int sl : slabs) {
            const int pm_eff = pm > 0 ? pm : auto_m, sl_eff = sl > 0 ? sl : auto_s;
            if ((pm == 0) != (sl == 0)) continue;  // the chosen pair, or an explicit grid point
            DiscSetup ds = disc_setup(defaults, r, s.radius, 3, segs.size());  // as the solve: one pass
            ds.buckets.patches_per_face = pm_eff;
            ds.buckets.slabs = sl_eff;
            ds.buckets.cell_scale = cs;
            ds.buckets.cell_aspect = ca;
            ds.tile_size = uint32_t(tile);
            PassCounters pc;
            DiscEstimator est(*cpu, m, clips, normals, ds);
            VertexSums sums(m.size());
            est.add_pass(segs, sums, pc, "", {});
            uint64_t cand = 0, hits = 0;
            for (size_t v = 0; v < sums.size(); ++v) cand += sums.cand[v], hits += sums.front[v].hits;
            std::printf("%d,%d,%d,%g,%.2f,%d,%zu,%zu,%zu,%.3f,%.3f,%.3f,%.3f,%llu,%llu,%.4f\n", pm_eff, sl_eff, tile,
                        cs, est.frames().cell_aspect, pm == 0 && ca == 0.f ? 1 : 0, pc.binned_rays,
                        est.buckets().bytes(), est.tiles().entries.size(), pc.bucket_seconds, pc.pair_seconds,
                        pc.estimate_seconds, pc.build_seconds() + pc.estimate_seconds, (unsigned long long)cand,
                        (unsigned long long)hits, double(hits) / double(std::max<uint64_t>(cand, 1)));
            std::fflush(stdout);
          }
  return 0;
}
