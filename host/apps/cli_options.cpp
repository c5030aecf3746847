// CLI11 definitions of tpde-cl's flags.
#include "apps/cli_options.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>

#include <tpde/version.h>

namespace tpde::cli {

std::string flag_of(const std::string& setting) {
  static const std::map<std::string, std::string> flags = {
      {"crease_degrees", "--crease-angle"}, {"max_edge", "--max-edge"}, {"max_bounces", "--max-bounces"},
      {"patches_per_face", "--patches"},    {"tile_size", "--tile-size"},     {"sun_diameter", "--sun-diameter"}};
  const auto it = flags.find(setting);
  return it != flags.end() ? it->second : "--" + setting;
}

namespace {

// "A" or "A,B,C": one value for all three, or three; false when malformed or not finite.
bool parse_triple(const std::string& text, std::array<float, 3>& out) {
  float v[3];
  char tail = 0;
  const int n = std::sscanf(text.c_str(), "%f,%f,%f%c", &v[0], &v[1], &v[2], &tail);
  if (n == 3 && text.find_first_of(" \t") == std::string::npos) {
    out = {v[0], v[1], v[2]};
  } else if (std::sscanf(text.c_str(), "%f%c", &v[0], &tail) == 1 && text.find_first_of(" \t,") == std::string::npos) {
    out = {v[0], v[0], v[0]};
  } else {
    return false;
  }
  return std::isfinite(out[0] + out[1] + out[2]);
}

bool parse_direction(const std::string& text, std::array<float, 3>& out) {
  return std::count(text.begin(), text.end(), ',') == 2 && parse_triple(text, out);
}

}  // namespace

int parse(int argc, char** argv, Command& cmd) {
  CLI::App app{"tpde-cl: radiosity of diffuse scenes by density estimation on the tangent plane\n"
               "(photon paths traced with Embree, disc crossings counted per mesh vertex on the CPU\n"
               "or an OpenCL device). Irradiance and radiosity are in W/m^2 per channel, scene units.",
               "tpde-cl"};
  Options& o = cmd.solve;
  std::string device = "auto", estimator = "tpde", camera, size = "640x480", quantity = "radiosity";
  std::string sky, up, sun;
  std::vector<std::string> emit;
  float sun_diameter = 0.53f;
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
  app.add_option("--sky", sky, "Uniform sky radiance R,G,B (or one value) over the hemisphere around --up, W/(m^2 sr)");
  app.add_option("--up", up, "X,Y,Z: the zenith of --sky (default 0,1,0)");
  app.add_option("--sun", sun, "X,Y,Z:R,G,B: direction toward the sun, and its irradiance on a surface facing it (W/m^2)");
  app.add_option("--sun-diameter", sun_diameter, "Angular diameter of the sun, degrees")
      ->capture_default_str()->check(CLI::Range(0.0, 89.9));
  app.add_option("--emit", emit, "NAME=R,G,B (or one value): material NAME emits this radiance, W/(m^2 sr) (repeatable)")
      ->allow_extra_args(false);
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
  if (!sky.empty() && !parse_triple(sky, o.sky)) return usage_error("--sky: expected R,G,B or one value, got '" + sky + "'");
  if (!up.empty() && !parse_direction(up, o.up)) return usage_error("--up: expected X,Y,Z, got '" + up + "'");
  if (!sun.empty()) {
    Sun s;
    const size_t colon = sun.find(':');
    if (colon == std::string::npos || !parse_direction(sun.substr(0, colon), s.direction) ||
        !parse_triple(sun.substr(colon + 1), s.irradiance))
      return usage_error("--sun: expected X,Y,Z:R,G,B (direction toward the sun, irradiance), got '" + sun + "'");
    s.diameter_degrees = sun_diameter;
    o.sun = s;
  }
  for (const std::string& e : emit) {
    const size_t eq = e.rfind('=');
    std::array<float, 3> ke;
    if (eq == std::string::npos || eq == 0 || !parse_triple(e.substr(eq + 1), ke))
      return usage_error("--emit: expected NAME=R,G,B or NAME=V, got '" + e + "'");
    cmd.emit.emplace_back(e.substr(0, eq), ke);
  }
  cmd.render.sky = o.sky;
  cmd.render.up = o.up;
  try {
    validate(o);  // the light settings' ranges, in the library's words, before any work
  } catch (const OptionError& e) {
    return usage_error(flag_of(e.setting()) + ": " + e.what());
  }
  if (!cmd.list_devices && cmd.scene.empty()) return usage_error("a scene file is required");
  return -1;
}

}  // namespace tpde::cli
