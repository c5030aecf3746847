// tpde-cl: command-line front end. Loads a scene, solves it and writes PLY (and JSON stats).
// Exit status: 0 success, 1 bad input or run-time failure, 2 usage error.
#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "atomic_file.h"
#include "errors.h"
#include "estimator.h"
#include "obj_loader.h"
#include "pipeline.h"
#include "ply_writer.h"
#include "render.h"

#ifndef TPDE_VERSION
#define TPDE_VERSION "0.1.0"
#endif

using namespace tpde;

int main(int argc, char** argv) {
  CLI::App app{"tpde-cl: radiosity of diffuse scenes by density estimation on the tangent plane\n"
               "(photon paths traced with Embree, disc crossings counted per mesh vertex on the CPU\n"
               "or an OpenCL device). Irradiance and radiosity are in W/m^2 per channel, scene units.",
               "tpde-cl"};
  Options o;
  std::string scene_path, output, stats_path;
  bool ascii = false, list = false, quiet = false, no_plucker = false;
  bool no_concave = false, no_boundary = false, no_crease = false;
  int threads = 0;
  app.add_option("scene", scene_path, "Wavefront OBJ scene (MTL: Kd reflectance, Ke emitted radiance)");
  app.add_option("--device", o.device, "cpu | pocl | opencl | opencl:P:D | auto (PoCL when present, else cpu)")
      ->capture_default_str();
  app.add_flag("--list-devices", list, "List OpenCL platforms and devices, then exit");
  app.add_option("--estimator", o.estimator, "tpde (discs crossed by photon paths) or photonmap (impacts in a sphere, for comparison)")
      ->capture_default_str()->check(CLI::IsMember({"tpde", "photonmap"}));
  app.add_option("--photons", o.photons, "Photons to trace")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--radius", o.radius, "Disc radius in scene units (default: 0.038 R (photons / 1e6)^(-1/6), R the bounding-sphere radius)")
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", o.seed, "Random seed; the same seed gives the same output")->capture_default_str();
  app.add_option("--passes", o.passes, "Trace and estimate in K passes whose sums add up (bounds memory)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--max-edge", o.max_edge, "Refine the output mesh until every edge is at most L (scene units)")
      ->check(CLI::PositiveNumber);
  app.add_option("--crease-angle", o.crease_degrees, "Split vertex normals where faces differ by more (degrees)")
      ->capture_default_str()->check(CLI::Range(0.0, 180.0));
  app.add_option("--max-bounces", o.max_bounces, "Safety cap on a photon's bounces")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--threads", threads, "Worker threads (default: all cores)")->check(CLI::PositiveNumber);
  app.add_option("-o,--output", output, "Output PLY (default: SCENE's name with .ply, in the current folder)");
  app.add_option("--stats", stats_path, "Write run statistics as JSON");
  app.add_flag("--ascii", ascii, "Write ASCII PLY instead of binary little-endian");
  std::string image, camera, size = "640x480";
  double exposure = 0;
  app.add_option("--image", image, "Also render the solution to a PNG");
  app.add_option("--camera", camera, "\"ex,ey,ez;tx,ty,tz;ux,uy,uz;fov\" (default: the scene's tpde-camera comment, else framing it)");
  app.add_option("--size", size, "Image size WxH")->capture_default_str();
  std::string quantity = "radiosity";
  app.add_option("--image-quantity", quantity, "What the image shows: radiosity (B/pi) or irradiance (E/pi)")
      ->capture_default_str()->check(CLI::IsMember({"radiosity", "irradiance"}));
  app.add_option("--exposure", exposure, "Multiplier of radiance B/pi for the image (default: automatic)")->check(CLI::PositiveNumber);
  app.add_flag("--no-plucker", no_plucker, "Skip the Plücker pre-test (exact disc test only)");
  app.add_flag("--no-concave-fix", no_concave, "Off: segments whose first hit is on the vertex's mesh count up to the second hit (paper 3.6.1)");
  app.add_flag("--no-boundary-fix", no_boundary, "Off: divide a segment by the part of the disc its origin can reach (paper 3.6.2)");
  app.add_flag("--no-crease-fix", no_crease, "Off: clip discs to the free space at creases between surfaces");
  app.add_option("--patches", o.patches_per_face, "Direction patches per cube-face edge (default: from radius and rays)")
      ->check(CLI::Range(1, 64));
  app.add_option("--slabs", o.slabs, "Depth slabs per direction patch (default: chosen)")->check(CLI::Range(1, 64));
  app.add_option("--tile-size", o.tile_size, "Vertices per tile")->capture_default_str()->check(CLI::Range(1, 4096));
  app.add_option("--memory", o.memory, "Memory budget in bytes: passes are chosen so one pass's rays fit, and OpenCL rays go in chunks within it")
      ->check(CLI::PositiveNumber);
  app.add_flag("-q,--quiet", quiet, "No progress or summary on stderr");
  app.set_version_flag("--version", std::string("tpde-cl ") + TPDE_VERSION);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "tpde-cl: " << e.what() << "\nRun with --help for usage.\n";
    return 2;
  }
  o.plucker = !no_plucker;
  o.progress = !quiet;
  o.concave_fix = !no_concave;
  o.boundary_fix = !no_boundary;
  o.crease_fix = !no_crease;

  auto log = [&](const std::string& s) {
    if (!quiet) std::cerr << "tpde-cl: " << s << "\n";
  };
  try {
    if (list) {
      auto devs = list_cl_devices();
      if (devs.empty()) std::cout << "no OpenCL platforms found\n";
      for (const auto& d : devs)
        std::cout << "opencl:" << d.platform << ":" << d.device << "  " << d.platform_name << ": " << d.device_name
                  << "  (" << d.compute_units << " compute units, " << (d.global_mem >> 20) << " MiB, max allocation "
                  << (d.max_alloc >> 20) << " MiB)\n";
      return 0;
    }
    if (scene_path.empty()) {
      std::cerr << "tpde-cl: a scene file is required\nRun with --help for usage.\n";
      return 2;
    }
    if (o.device != "auto" && o.device != "cpu" && o.device != "pocl" && o.device != "opencl" &&
        o.device.rfind("opencl:", 0) != 0) {
      std::cerr << "tpde-cl: --device: expected cpu, pocl, opencl, opencl:P:D or auto, got '" << o.device << "'\n";
      return 2;
    }
    if (output.empty()) output = std::filesystem::path(scene_path).stem().string() + ".ply";
    RenderOptions ro;
    ro.exposure = exposure;
    ro.progress = !quiet;
    ro.irradiance = quantity == "irradiance";
    {
      char x = 0, tail = 0;
      if (std::sscanf(size.c_str(), "%d%c%d%c", &ro.width, &x, &ro.height, &tail) != 3 || (x != 'x' && x != 'X') ||
          ro.width < 1 || ro.height < 1 || ro.width > 16384 || ro.height > 16384) {
        std::cerr << "tpde-cl: --size: expected WxH (1..16384), got '" << size << "'\n";
        return 2;
      }
    }
    if (!camera.empty()) {
      try {
        ro.camera = parse_camera(camera);
      } catch (const std::invalid_argument& e) {
        std::cerr << "tpde-cl: " << e.what() << "\n";
        return 2;
      }
    }
    install_interrupt_cleanup();
    std::unique_ptr<tbb::global_control> limit;
    if (threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);

    LoadResult lr = load_obj(scene_path);
    for (const auto& w : lr.warnings) std::cerr << "tpde-cl: warning: " << w << "\n";
    Solution sol = solve(lr.scene, o, log);
    for (const auto& w : sol.warnings) std::cerr << "tpde-cl: warning: " << w << "\n";
    write_ply(output, lr.scene, sol, ascii);
    double used_exposure = 0;
    if (!image.empty()) used_exposure = render_png(image, lr.scene, sol, ro);
    if (!stats_path.empty())
      write_atomically(stats_path, [&](std::ostream& f) { f << sol.stats.to_json().dump(2) << "\n"; });
    const Stats& s = sol.stats;
    char line[512];
    std::snprintf(line, sizeof line,
                  "%llu photons, %llu segments (%zu B each), %llu vertices, r = %g; trace %.3f s, build %.3f s, "
                  "estimate %.3f s, total %.3f s; %llu candidates, %llu hits",
                  (unsigned long long)s.photons, (unsigned long long)s.segments, sizeof(Segment),
                  (unsigned long long)s.vertices, s.radius, s.trace_seconds, s.build_seconds, s.estimate_seconds,
                  s.total_seconds, (unsigned long long)s.candidates, (unsigned long long)s.hits);
    log(line);
    if (s.capped_photons) log("warning: " + std::to_string(s.capped_photons) + " photons stopped by --max-bounces");
    log("wrote " + output + (stats_path.empty() ? "" : ", " + stats_path) +
        (image.empty() ? "" : ", " + image + " (" + std::to_string(ro.width) + "x" + std::to_string(ro.height) +
                                  ", exposure " + std::to_string(used_exposure) + ")"));
    return 0;
  } catch (const InputError& e) {
    std::cerr << "tpde-cl: " << e.what() << "\n";
    return 1;
  } catch (const std::invalid_argument& e) {
    std::cerr << "tpde-cl: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "tpde-cl: error: " << e.what() << "\n";
    return 1;
  }
}
