// tpde-bench-sweep: run time against error. For the scenes with exact answers (a polygon light over
// a black floor, the six-mesh furnace box, small squares under a light, a low occluder over a
// floor), a sweep of photon counts, disc radii, estimators and seeds; one CSV row per run with
// trace, build and estimate seconds, relative RMS error, bias and the error on edge vertices.
// Radius "auto" (rule column) runs tpde-cl's default, a radius per vertex from the pilot
// (host/solve/vertex_radius.h); "sphere" the scene-wide rule 0.038 R (N / 1e6)^(-1/6) (--radius-rule
// sphere); the radius column is then the median. bench/sweep.sh plots it.
// --samplers random,sobol runs each setting with both photon samplers (bench/sampler.sh); sobol:K
// the Sobol sampler with --replicates K (bench/stderr.sh).
//   rel_rms = sqrt(sum e^2 / sum ref^2), bias = sum e / sum ref, edge_rel_err = the same ratio
//   over the edge vertices (box edges and corners, floor rim, square corners, shadow outline);
//   within1, within2 = the fractions of the vertices whose |e| is at most 1 and 2 combined errors
//   (sqrt(stderr^2 + bias^2)); noise1, noise2 the same for the standard errors alone; with
//   --target, the photons the rounds used and the error they predicted (Stats::error_rms); true_rel
//   the area-weighted RMS over the vertices of e / ref, the predicted figure's true counterpart.
#include <tpde/devices.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>

#include <tpde/load.h>
#include <tpde/solution.h>
#include "estimate/estimator.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

struct Reference {
  double value;
  bool edge;
};
// The exact irradiance at a sample vertex (world position, normal), or nothing where the scene
// has no reference (lights, the occluder itself).
using ReferenceFn = std::function<std::optional<Reference>(P3 x, P3 n)>;

struct SweepScene {
  std::string name, path;
  ReferenceFn ref;
};

std::vector<SweepScene> make_scenes(const std::string& dir) {
  std::vector<SweepScene> out;
  LightOverFloor lf;
  lf.res = 24;
  write_light_over_floor(dir + "/lf.obj", lf);
  const double a = lf.light_size / 2;
  const std::vector<P3> lf_light{{-a, lf.height, -a}, {-a, lf.height, a}, {a, lf.height, a}, {a, lf.height, -a}};
  out.push_back({"light_over_floor", dir + "/lf.obj", [=](P3 x, P3) -> std::optional<Reference> {
                   if (std::fabs(x[1]) > 1e-6) return std::nullopt;
                   bool rim = std::fabs(std::fabs(x[0]) - 1) < 1e-6 || std::fabs(std::fabs(x[2]) - 1) < 1e-6;
                   return Reference{lambert_irradiance(lf_light, x, {0, 1, 0}, lf.radiance), rim};
                 }});
  FurnaceBox fb;
  fb.six_meshes = true;
  fb.res = 12;
  write_furnace_box(dir + "/box.obj", fb);
  out.push_back({"furnace_box", dir + "/box.obj", [=](P3 x, P3) -> std::optional<Reference> {
                   int on = 0;
                   for (int k = 0; k < 3; ++k) on += std::fabs(std::fabs(x[k]) - 1) < 1e-6;
                   return Reference{M_PI * fb.radiance / (1 - fb.reflectance), on >= 2};
                 }});
  SmallSquares sq;
  write_small_squares(dir + "/squares.obj", sq);
  const std::vector<P3> sq_light{{-0.5, 1, -0.5}, {-0.5, 1, 0.5}, {0.5, 1, 0.5}, {0.5, 1, -0.5}};
  out.push_back({"small_squares", dir + "/squares.obj", [=](P3 x, P3) -> std::optional<Reference> {
                   if (x[1] > 0.5) return std::nullopt;
                   return Reference{lambert_irradiance(sq_light, x, {0, 1, 0}, sq.radiance), true};
                 }});
  LowOccluder lo;
  write_low_occluder(dir + "/occluder.obj", lo);
  out.push_back({"low_occluder", dir + "/occluder.obj", [=](P3 x, P3 n) -> std::optional<Reference> {
                   if (std::fabs(x[1]) > 1e-6 || n[1] < 0.99) return std::nullopt;
                   const double d = std::max(std::fabs(x[0]), std::fabs(x[2]));
                   return Reference{low_occluder_irradiance(lo, x[0], x[2]), std::fabs(d - lo.occluder / 2) < 0.06};
                 }});
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Run time against error on exact scenes; CSV on stdout", "tpde-bench-sweep"};
  std::string dir = "build/bench/sweep";
  std::vector<std::string> photons{"100000", "300000", "1000000"};
  std::vector<std::string> radii{"0.01", "0.014", "0.02", "0.028", "0.04", "0.057", "0.08", "0.113", "auto"};
  std::vector<std::string> estimators{"cpu", "pocl", "photonmap"};
  std::vector<std::string> wanted{"light_over_floor", "furnace_box", "small_squares", "low_occluder"};
  std::vector<std::string> samplers{"random"};
  int seeds = 2;
  app.add_option("--dir", dir)->capture_default_str();
  app.add_option("--scenes", wanted, "comma-separated")->delimiter(',')->capture_default_str();
  app.add_option("--photons", photons, "comma-separated")->delimiter(',')->capture_default_str();
  app.add_option("--radii", radii,
                 "comma-separated fractions of the bounding-sphere radius, auto (per vertex) or sphere")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--estimators", estimators, "cpu, pocl, photonmap")->delimiter(',')->capture_default_str();
  app.add_option("--seeds", seeds)->capture_default_str();
  app.add_option("--samplers", samplers, "random, sobol")->delimiter(',')->capture_default_str();
  double target = 0;
  app.add_option("--target", target, "--target-error for every run (rounds of --photons; 0: one round)");
  std::string direct = "rays";
  app.add_option("--direct", direct, "rays (shadow rays, tpde-cl's default) or photons")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::filesystem::create_directories(dir);

  std::printf(
      "scene,estimator,photons,rule,radius_fraction,radius,seed,trace_s,build_s,estimate_s,total_s,rel_rms,bias,edge_"
      "rel_err,"
      "sampler,within1,within2,noise1,noise2,target,photons_used,predicted,true_rel\n");
  for (const SweepScene& sc : make_scenes(dir)) {
    if (std::find(wanted.begin(), wanted.end(), sc.name) == wanted.end()) continue;
    LoadResult lr = load_obj(sc.path);
    const Scene& s = lr.scene;
    for (const std::string& est : estimators) {
      if (est == "pocl" && !pocl_available()) continue;
      for (const std::string& np : photons)
        for (const std::string& rf : radii)
          for (const std::string& sampler : samplers)
            for (int seed = 1; seed <= seeds; ++seed) {
              Options o;
              o.sampler = sampler.rfind("sobol", 0) == 0 ? Sampler::Sobol : Sampler::Random;
              if (sampler.rfind("sobol:", 0) == 0) o.replicates = std::stoull(sampler.substr(6));
              o.device = DeviceSpec::parse(est == "pocl" ? "pocl" : "cpu");
              o.estimator = est == "photonmap" ? EstimatorKind::PhotonMap : EstimatorKind::Tpde;
              o.photons = std::stoull(np);
              o.direct = direct == "photons" ? Direct::Photons : Direct::Rays;
              o.target_error = target;
              if (target > 0) o.time_limit = 600;  // a bound; the rounds stop at the target
              const bool rule = rf == "auto" || rf == "sphere";
              o.radius = rule ? 0.f : std::stof(rf) * s.radius;
              o.radius_rule = rf == "sphere" ? RadiusRule::Sphere : RadiusRule::Pilot;
              o.seed = uint64_t(seed);
              Solution sol = solve(s, o);
              double se = 0, ref2 = 0, esum = 0, rsum = 0, edge_e = 0, edge_r = 0;
              uint64_t n = 0, within1 = 0, within2 = 0, noise1 = 0, noise2 = 0;
              // (e, ref, vertex area): the true error in the summary's terms (area-weighted).
              std::vector<std::array<double, 3>> pairs;
              const std::vector<double> area = vertex_areas(sol.mesh);
              for (size_t v = 0; v < sol.mesh.size(); ++v) {
                P3 x{sol.mesh.pos[v].x + s.offset[0], sol.mesh.pos[v].y + s.offset[1], sol.mesh.pos[v].z + s.offset[2]};
                auto ref = sc.ref(x, {sol.mesh.nrm[v].x, sol.mesh.nrm[v].y, sol.mesh.nrm[v].z});
                if (!ref) continue;
                const double e = sol.irradiance[v][0] - ref->value;
                se += e * e, ref2 += ref->value * ref->value, esum += e, rsum += ref->value;
                if (ref->edge) edge_e += e, edge_r += ref->value;
                const double sigma = sol.irradiance_stderr[v][0];
                const double all = std::hypot(sigma, sol.irradiance_bias.empty() ? 0.0 : sol.irradiance_bias[v][0]);
                ++n, within1 += std::fabs(e) <= all, within2 += std::fabs(e) <= 2 * all;
                noise1 += std::fabs(e) <= sigma, noise2 += std::fabs(e) <= 2 * sigma;
                pairs.push_back({e, ref->value, area[v]});
              }
              const Stats& st = sol.stats;
              // Over the vertices whose reference is at least 1% of the mean, as error_summary counts.
              double mean_ref = 0, area_sum = 0, rel2 = 0, counted = 0;
              for (const auto& p : pairs) mean_ref += p[1] * p[2], area_sum += p[2];
              mean_ref /= std::max(area_sum, 1e-300);
              for (const auto& p : pairs)
                if (p[1] >= 0.01 * mean_ref && p[1] > 0) rel2 += p[2] * (p[0] / p[1]) * (p[0] / p[1]), counted += p[2];
              std::printf(
                  "%s,%s,%llu,%s,%.4g,%g,%d,%.4f,%.4f,%.4f,%.4f,%.6f,%.6f,%.6f,%s,%.4f,%.4f,%.4f,%.4f,%g,%llu,%.6f,%."
                  "6f\n",
                  sc.name.c_str(), est.c_str(), (unsigned long long)o.photons, rule ? rf.c_str() : "fixed",
                  st.radius / s.radius, st.radius, seed, st.trace_seconds, st.build_seconds, st.estimate_seconds,
                  st.total_seconds, std::sqrt(se / ref2), esum / rsum, edge_r > 0 ? edge_e / edge_r : 0.0,
                  sampler.c_str(), n ? double(within1) / double(n) : 0.0, n ? double(within2) / double(n) : 0.0,
                  n ? double(noise1) / double(n) : 0.0, n ? double(noise2) / double(n) : 0.0, target,
                  (unsigned long long)st.photons, st.error_rms, counted > 0 ? std::sqrt(rel2 / counted) : 0.0);
              std::fflush(stdout);
            }
    }
  }
  return 0;
}
