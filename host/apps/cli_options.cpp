// CLI11 definitions of tpde-cl's flags.
#include "apps/cli_options.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <map>

#include <tpde/version.h>

namespace tpde::cli {

std::string flag_of(const std::string& setting) {
  static const std::map<std::string, std::string> flags = {
      {"crease_degrees", "--crease-angle"}, {"max_edge", "--max-edge"}, {"max_bounces", "--max-bounces"},
      {"patches_per_face", "--patches"},    {"tile_size", "--tile-size"}};
  const auto it = flags.find(setting);
  return it != flags.end() ? it->second : "--" + setting;
}

int parse(int argc, char** argv, Command& cmd) {
  CLI::App app{"tpde-cl: radiosity of diffuse scenes by density estimation on the tangent plane\n"
               "(photon paths traced with Embree, disc crossings counted per mesh vertex on the CPU\n"
               "or an OpenCL device). Irradiance and radiosity are in W/m^2 per channel, scene units.",
               "tpde-cl"};
  Options& o = cmd.solve;
  std::string device = "auto", estimator = "tpde", camera, size = "640x480", quantity = "radiosity";
  bool no_plucker = false, no_concave = false, no_boundary = false, no_crease = false;
  app.add_option("scene", cmd.scene, "Wavefront OBJ scene (MTL: Kd reflectance, Ke emitted radiance)");
  app.add_option("--device", device, "cpu | pocl | opencl | opencl:P:D | auto (PoCL when present, else cpu)")
      ->capture_default_str();
  app.add_flag("--list-devices", cmd.list_devices, "List OpenCL platforms and devices, then exit");
  app.add_option("--estimator", estimator,
                 "tpde (discs crossed by photon paths) or photonmap (impacts in a sphere, for comparison)")
      ->capture_default_str()->check(CLI::IsMember({"tpde", "photonmap"}));
  app.add_option("--photons", o.photons, "Photons to trace")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--radius", o.radius,
                 "Disc radius in scene units (default: 0.038 R (photons / 1e6)^(-1/6), R the bounding-sphere radius)")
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
  app.add_option("--threads", cmd.threads, "Worker threads (default: all cores)")->check(CLI::PositiveNumber);
  app.add_option("-o,--output", cmd.output, "Output PLY (default: SCENE's name with .ply, in the current folder)");
  app.add_option("--stats", cmd.stats, "Write run statistics as JSON");
  app.add_flag("--ascii", cmd.ascii, "Write ASCII PLY instead of binary little-endian");
  app.add_option("--image", cmd.image, "Also render the solution to a PNG");
  app.add_option("--camera", camera,
                 "\"ex,ey,ez;tx,ty,tz;ux,uy,uz;fov\" (default: the scene's tpde-camera comment, else framing it)");
  app.add_option("--size", size, "Image size WxH")->capture_default_str();
  app.add_option("--image-quantity", quantity, "What the image shows: radiosity (B/pi) or irradiance (E/pi)")
      ->capture_default_str()->check(CLI::IsMember({"radiosity", "irradiance"}));
  app.add_option("--exposure", cmd.render.exposure, "Multiplier of radiance B/pi for the image (default: automatic)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--no-plucker", no_plucker, "Skip the Plücker pre-test (exact disc test only)");
  app.add_flag("--no-concave-fix", no_concave,
               "Off: segments whose first hit is on the vertex's mesh count up to the second hit (paper 3.6.1)");
  app.add_flag("--no-boundary-fix", no_boundary,
               "Off: divide a segment by the part of the disc its origin can reach (paper 3.6.2)");
  app.add_flag("--no-crease-fix", no_crease, "Off: clip discs to the free space at creases between surfaces");
  app.add_flag("--one-sided", o.one_sided,
               "Count crossings from the front of each disc only, as the paper (default: both sides of every mesh "
               "photons reach from behind)");
  app.add_flag("--two-sided-emitters", o.two_sided_emitters,
               "Emitters emit from both sides of their faces (default: along the counter-clockwise normal only)");
  app.add_option("--patches", o.patches_per_face, "Direction patches per cube-face edge (default: from radius and rays)")
      ->check(CLI::Range(1, 64));
  app.add_option("--slabs", o.slabs, "Depth slabs per direction patch (default: chosen)")->check(CLI::Range(1, 64));
  app.add_option("--tile-size", o.tile_size, "Vertices per tile")->capture_default_str()->check(CLI::Range(1, 4096));
  app.add_option("--memory", o.memory,
                 "Memory budget in bytes: passes are chosen so one pass's rays fit, and OpenCL rays go in chunks within it")
      ->check(CLI::PositiveNumber);
  app.add_flag("-q,--quiet", cmd.quiet, "No progress or summary on stderr");
  app.set_version_flag("--version", std::string("tpde-cl ") + TPDE_VERSION);

  auto usage_error = [](const std::string& what) {
    std::cerr << "tpde-cl: " << what << "\nRun with --help for usage.\n";
    return 2;
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return usage_error(e.what());
  }
  o.plucker = !no_plucker;
  o.progress = !cmd.quiet;
  o.concave_fix = !no_concave;
  o.boundary_fix = !no_boundary;
  o.crease_fix = !no_crease;
  o.estimator = estimator == "photonmap" ? EstimatorKind::PhotonMap : EstimatorKind::Tpde;
  cmd.render.progress = !cmd.quiet;
  cmd.render.irradiance = quantity == "irradiance";
  try {
    o.device = DeviceSpec::parse(device);
    if (!camera.empty()) cmd.render.camera = parse_camera(camera);
  } catch (const OptionError& e) {
    return usage_error(flag_of(e.setting()) + ": " + e.what());
  }
  char x = 0, tail = 0;
  if (std::sscanf(size.c_str(), "%d%c%d%c", &cmd.render.width, &x, &cmd.render.height, &tail) != 3 ||
      (x != 'x' && x != 'X') || cmd.render.width < 1 || cmd.render.height < 1 || cmd.render.width > 16384 ||
      cmd.render.height > 16384)
    return usage_error("--size: expected WxH, each between 1 and 16384, got '" + size + "'");
  if (!cmd.list_devices && cmd.scene.empty()) return usage_error("a scene file is required");
  return -1;
}

}  // namespace tpde::cli
