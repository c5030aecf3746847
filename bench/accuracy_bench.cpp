// tpde-bench-accuracy: bias by region and error on small objects, for tpde with and without its
// corrections and for the photon map, on scenes with exact answers. Prints a Markdown table.
//   furnace (one mesh, six meshes), L-shaped room, sphere furnace: E = pi Le / (1 - rho);
//   small squares under a light (paper fig. 19) and a low occluder (fig. 17-18): Lambert.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>

#include <tpde/load.h>
#include <tpde/solution.h>
#include "testkit/scene_gen.h"

using namespace tpde;
namespace fs = std::filesystem;

namespace {

struct Variant {
  const char* name;
  std::function<void(Options&)> set;
};

P3 world(const Scene& s, const Solution& sol, size_t v) {
  return {sol.mesh.pos[v].x + s.offset[0], sol.mesh.pos[v].y + s.offset[1], sol.mesh.pos[v].z + s.offset[2]};
}

// Mean relative error of E (channel 0) per region; region() returns "" to leave a vertex out.
std::map<std::string, double> bias(const Scene& s, const Solution& sol, double exact,
                                   const std::function<std::string(P3)>& region) {
  std::map<std::string, std::pair<double, int>> acc;
  for (size_t v = 0; v < sol.mesh.size(); ++v) {
    std::string g = region(world(s, sol, v));
    if (g.empty()) continue;
    acc[g].first += sol.irradiance[v][0] / exact - 1;
    acc[g].second++;
  }
  std::map<std::string, double> out;
  for (auto& [k, a] : acc) out[k] = a.first / a.second;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Accuracy of tpde (corrections on/off) and the photon map on exact scenes", "tpde-bench-accuracy"};
  uint64_t photons = 2000000;
  std::string dir = "build/bench/accuracy";
  app.add_option("--photons", photons)->capture_default_str();
  app.add_option("--dir", dir, "where the generated scenes go")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  fs::create_directories(dir);

  const std::vector<Variant> variants = {
      {"tpde", [](Options&) {}},
      {"tpde, paper corrections only", [](Options& o) { o.crease_fix = false; }},
      {"tpde, no corrections", [](Options& o) { o.crease_fix = o.concave_fix = o.boundary_fix = false; }},
      {"photon map", [](Options& o) { o.estimator = EstimatorKind::PhotonMap; }},
  };
  auto run = [&](const std::string& obj, float r, const Variant& var) {
    LoadResult lr = load_obj(obj);
    Options o;
    o.device = DeviceSpec::parse("cpu");
    o.photons = photons;
    o.radius = r;
    var.set(o);
    return std::make_pair(std::move(lr), solve(lr.scene, o));
  };
  const double tol = 1e-4;
  std::printf("photons %llu per run; relative error of the mean irradiance per region (exact: 0)\n\n",
              (unsigned long long)photons);

  // Closed boxes, r = 0.1 in a 2-unit box.
  {
    FurnaceBox one, six;
    one.res = six.res = 20;
    six.six_meshes = true;
    write_furnace_box(dir + "/box1.obj", one);
    write_furnace_box(dir + "/box6.obj", six);
    auto region = [&](P3 p) -> std::string {
      double g[3] = {1 - std::fabs(p[0]), 1 - std::fabs(p[1]), 1 - std::fabs(p[2])};
      std::sort(g, g + 3);
      if (g[2] < tol) return "corner";
      if (g[1] < tol && g[2] > 0.15) return "edge";
      if (g[0] > 0.1 || (g[0] < tol && g[1] > 0.1)) return "interior";
      return "";
    };
    std::printf("| scene | estimator | interior | edges | corners |\n|---|---|---|---|---|\n");
    for (const char* f : {"box1", "box6"})
      for (const auto& var : variants) {
        auto [lr, sol] = run(dir + "/" + f + ".obj", 0.1f, var);
        auto b = bias(lr.scene, sol, 2 * M_PI, region);
        std::printf("| closed box, %s | %s | %+.1f%% | %+.1f%% | %+.1f%% |\n", f[3] == '1' ? "one mesh" : "six meshes",
                    var.name, 100 * b["interior"], 100 * b["edge"], 100 * b["corner"]);
      }
  }
  // L-shaped room (one mesh per surface), r = 0.05: concave edges, the convex edge, corners.
  {
    LRoom L;
    L.many_meshes = true;
    L.res = 20;
    write_l_room(dir + "/lroom.obj", L);
    auto region = [&](P3 p) -> std::string {
      if (std::fabs(p[0] - 1) < tol && std::fabs(p[2] - 1) < tol) return p[1] > 0.1 && p[1] < 0.9 ? "convex" : "";
      int near = 0;
      double far = 1e9;
      for (double d :
           {p[1], 1 - p[1], p[0], p[2], 2 - p[0], 2 - p[2], (p[2] > 1 ? 1 - p[0] : 1e9), (p[0] > 1 ? 1 - p[2] : 1e9)}) {
        if (std::fabs(d) < tol)
          ++near;
        else if (d > 0)
          far = std::min(far, d);
      }
      if (near >= 3) return "corner";
      if (near == 2 && far > 0.1) return "edge";
      if (near == 1 && far > 0.05) return "interior";
      return "";
    };
    std::printf(
        "\n| scene | estimator | interior | concave edges | convex edge | corners |\n|---|---|---|---|---|---|\n");
    for (const auto& var : variants) {
      auto [lr, sol] = run(dir + "/lroom.obj", 0.05f, var);
      auto b = bias(lr.scene, sol, 2 * M_PI, region);
      std::printf("| L-shaped room | %s | %+.1f%% | %+.1f%% | %+.1f%% | %+.1f%% |\n", var.name, 100 * b["interior"],
                  100 * b["edge"], 100 * b["convex"], 100 * b["corner"]);
    }
  }
  // Sphere furnace (smooth concave mesh), r = 0.15.
  {
    write_sphere_furnace(dir + "/sphere.obj", SphereFurnace{});
    std::printf("\n| scene | estimator | all vertices |\n|---|---|---|\n");
    for (const auto& var : variants) {
      auto [lr, sol] = run(dir + "/sphere.obj", 0.15f, var);
      auto b = bias(lr.scene, sol, 2 * M_PI, [](P3) { return std::string("all"); });
      std::printf("| inside of a sphere | %s | %+.1f%% |\n", var.name, 100 * b["all"]);
    }
  }
  // Small squares (4 cm, r = 0.04) and the low occluder (gap 0.01, r = 0.03).
  {
    SmallSquares sq;
    write_small_squares(dir + "/squares.obj", sq);
    LowOccluder lo;
    write_low_occluder(dir + "/occluder.obj", lo);
    const std::vector<P3> light{{-0.5, 1, -0.5}, {-0.5, 1, 0.5}, {0.5, 1, 0.5}, {0.5, 1, -0.5}};
    std::printf(
        "\n| scene | estimator | RMS error per square | umbra E / lit E | RMS error, lit floor "
        "|\n|---|---|---|---|---|\n");
    for (const auto& var : variants) {
      auto [lr, sol] = run(dir + "/squares.obj", 0.04f, var);
      std::map<uint32_t, std::pair<double, double>> per;  // mesh -> (sum estimate, sum exact)
      for (size_t v = 0; v < sol.mesh.size(); ++v) {
        P3 x = world(lr.scene, sol, v);
        if (x[1] > 0.5) continue;
        per[sol.mesh.mesh[v]].first += sol.irradiance[v][0];
        per[sol.mesh.mesh[v]].second += lambert_irradiance(light, x, {0, 1, 0}, sq.radiance);
      }
      double se = 0;
      for (auto& [m, e] : per) se += std::pow(e.first / e.second - 1, 2);
      auto [lr2, sol2] = run(dir + "/occluder.obj", 0.03f, var);
      double umbra = 0, lit_ref = 0, lit_se = 0;
      int nu = 0, nl = 0;
      for (size_t v = 0; v < sol2.mesh.size(); ++v) {
        P3 x = world(lr2.scene, sol2, v);
        if (std::fabs(x[1]) > tol || sol2.mesh.nrm[v].y < 0.99f) continue;
        double ex = low_occluder_irradiance(lo, x[0], x[2]);
        if (std::fabs(x[0]) < 0.2 && std::fabs(x[2]) < 0.2) umbra += sol2.irradiance[v][0], ++nu;
        if (std::fabs(x[0]) > 0.45 || std::fabs(x[2]) > 0.45) {
          lit_se += std::pow(sol2.irradiance[v][0] - ex, 2);
          lit_ref += ex * ex;
          ++nl;
        }
      }
      double lit_mean = std::sqrt(lit_ref / nl);
      std::printf("| squares / occluder | %s | %.1f%% | %.3f | %.1f%% |\n", var.name, 100 * std::sqrt(se / per.size()),
                  umbra / nu / lit_mean, 100 * std::sqrt(lit_se / lit_ref));
    }
  }
  return 0;
}
