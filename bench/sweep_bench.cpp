// tpde-bench-sweep: run time against error. For scenes with exact answers (a polygon light over a
// black floor: Lambert at each vertex; the six-mesh furnace box: pi Le / (1 - rho)), a sweep of
// photon counts, disc radii, estimators and seeds; one CSV row per run with trace, build and
// estimate seconds, relative RMS error, bias (mean relative error) and the error on edge
// vertices. bench/sweep.sh plots it.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "estimator.h"
#include "obj_loader.h"
#include "pipeline.h"
#include "scene_gen.h"

using namespace tpde;

int main(int argc, char** argv) {
  CLI::App app{"Run time against error on exact scenes; CSV on stdout", "tpde-bench-sweep"};
  std::string dir = "build/bench/sweep", photons_s = "100000,300000,1000000", radii_s = "0.005,0.01,0.02,0.04,0.08";
  std::string estimators_s = "cpu,pocl,photonmap";
  int seeds = 2;
  app.add_option("--dir", dir)->capture_default_str();
  app.add_option("--photons", photons_s, "comma-separated")->capture_default_str();
  app.add_option("--radii", radii_s, "comma-separated, as fractions of the bounding-sphere radius")->capture_default_str();
  app.add_option("--estimators", estimators_s, "cpu, pocl, photonmap")->capture_default_str();
  app.add_option("--seeds", seeds)->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string x;
    while (std::getline(ss, x, ',')) out.push_back(x);
    return out;
  };
  std::filesystem::create_directories(dir);
  LightOverFloor lf;
  lf.res = 24;
  write_light_over_floor(dir + "/lf.obj", lf);
  FurnaceBox fb;
  fb.six_meshes = true;
  fb.res = 12;
  write_furnace_box(dir + "/box.obj", fb);
  const double a = lf.light_size / 2;
  const std::vector<P3> light{{-a, lf.height, -a}, {-a, lf.height, a}, {a, lf.height, a}, {a, lf.height, -a}};

  std::printf("scene,estimator,photons,radius_fraction,radius,seed,trace_s,build_s,estimate_s,total_s,rel_rms,bias,edge_rel_err\n");
  for (const char* scene : {"light_over_floor", "furnace_box"}) {
    LoadResult lr = load_obj(dir + (scene[0] == 'l' ? "/lf.obj" : "/box.obj"));
    const Scene& s = lr.scene;
    for (const std::string& est : split(estimators_s)) {
      if (est == "pocl" && !pocl_available()) continue;
      for (const std::string& np : split(photons_s))
        for (const std::string& rf : split(radii_s))
          for (int seed = 1; seed <= seeds; ++seed) {
            Options o;
            o.device = est == "pocl" ? "pocl" : "cpu";
            o.estimator = est == "photonmap" ? "photonmap" : "tpde";
            o.photons = std::stoull(np);
            o.radius = std::stof(rf) * s.radius;
            o.seed = uint64_t(seed);
            Solution sol = solve(s, o);
            double se = 0, ref2 = 0, bias = 0, edge = 0;
            int n = 0, ne = 0;
            for (size_t v = 0; v < sol.mesh.size(); ++v) {
              P3 x{sol.mesh.pos[v].x + s.offset[0], sol.mesh.pos[v].y + s.offset[1], sol.mesh.pos[v].z + s.offset[2]};
              double ref;
              bool is_edge;
              if (scene[0] == 'l') {
                if (std::fabs(x[1]) > 1e-6) continue;  // light vertices
                ref = lambert_irradiance(light, x, {0, 1, 0}, lf.radiance);
                is_edge = std::fabs(std::fabs(x[0]) - 1) < 1e-6 || std::fabs(std::fabs(x[2]) - 1) < 1e-6;
              } else {
                ref = M_PI * fb.radiance / (1 - fb.reflectance);
                int on = 0;
                for (int k = 0; k < 3; ++k) on += std::fabs(std::fabs(x[k]) - 1) < 1e-6;
                is_edge = on >= 2;
              }
              const double e = sol.irradiance[v][0] - ref;
              se += e * e, ref2 += ref * ref, bias += e / std::max(ref, 1e-12), ++n;
              if (is_edge) edge += e / std::max(ref, 1e-12), ++ne;
            }
            const Stats& st = sol.stats;
            std::printf("%s,%s,%llu,%s,%g,%d,%.4f,%.4f,%.4f,%.4f,%.6f,%.6f,%.6f\n", scene, est.c_str(),
                        (unsigned long long)o.photons, rf.c_str(), o.radius, seed, st.trace_seconds, st.build_seconds,
                        st.estimate_seconds, st.total_seconds, std::sqrt(se / ref2), bias / n, ne ? edge / ne : 0.0);
            std::fflush(stdout);
          }
    }
  }
  return 0;
}
