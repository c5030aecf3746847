// CLI11 definitions of tpde-cl's flags.
#include "apps/cli_options.h"

#include "apps/help_formatter.h"
#include "scene/mtl_reader.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include <tpde/version.h>

namespace tpde::cli {

std::string flag_of(const std::string& setting) {
  static const std::map<std::string, std::string> flags = {
      {"crease_degrees", "--crease-angle"}, {"max_edge", "--max-edge"},     {"max_bounces", "--max-bounces"},
      {"patches_per_face", "--patches"},    {"tile_size", "--tile-size"},   {"sun_diameter", "--sun-diameter"},
      {"target_error", "--target-error"},   {"time_limit", "--time-limit"}, {"direct_samples", "--direct-samples"}};
  const auto it = flags.find(setting);
  return it != flags.end() ? it->second : "--" + setting;
}

namespace {

std::string lower_extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

}  // namespace

MeshFormat mesh_format_of(const std::string& path) {
  const std::string e = lower_extension(path);
  if (e.empty() || e == ".ply") return MeshFormat::Ply;
  if (e == ".glb") return MeshFormat::Glb;
  if (e == ".gltf") return MeshFormat::Gltf;
  throw std::invalid_argument("unknown extension '" + e + "': expected .ply, .glb or .gltf");
}

ImageFormat image_format_of(const std::string& path) {
  const std::string e = lower_extension(path);
  if (e.empty() || e == ".png") return ImageFormat::Png;
  if (e == ".exr") return ImageFormat::Exr;
  throw std::invalid_argument("unknown extension '" + e + "': expected .png or .exr");
}

namespace {

// A usage error: the flag, what went wrong; parse() turns it into exit status 2.
struct UsageError {
  std::string what;
};

// The value of a numeric flag, read whole (from_chars: no trailing text, no wrap-around, no
// locale); on failure the message says the flag's accepted range in words.
template <class T>
T number(const std::string& flag, const std::string& text, const std::string& range) {
  T v{};
  const char* b = text.data();
  const char* e = b + text.size();
  if (std::is_unsigned_v<T> && b < e && *b == '-') b = e;  // from_chars would refuse it too; be explicit
  const auto r = std::from_chars(b, e, v);
  if constexpr (std::is_integral_v<T>) {
    // A count with a decimal suffix, k or K, M, G, T (--photons 4M, 2.5k, --threads 1k): a whole
    // number that the type holds, after a product within 1e-9 of one is taken as it (0.3k is 300).
    static const std::map<char, double> scale = {{'k', 1e3}, {'K', 1e3}, {'M', 1e6}, {'G', 1e9}, {'T', 1e12}};
    const auto unit = b < e ? scale.find(e[-1]) : scale.end();
    if (unit != scale.end()) {
      double d = 0;
      const auto rd = std::from_chars(b, e - 1, d);
      const double raw = d * unit->second, whole = std::nearbyint(raw);
      const double top = std::is_unsigned_v<T> ? 18446744073709551616.0 : double(std::numeric_limits<T>::max()) + 1.0;
      if (rd.ec == std::errc() && rd.ptr == e - 1 && std::fabs(raw - whole) <= 1e-9 * std::max(1.0, whole) &&
          whole >= 0 && whole < std::min(top, double(std::numeric_limits<T>::max()) + 1.0))
        return T(whole);
      throw UsageError{flag + ": " + range + ", got '" + text + "'"};
    }
  }
  if constexpr (std::is_integral_v<T>) {
    // A count in scientific notation (--photons 1e6, 2.5e5) is fine when it is a whole number
    // that the type holds.
    if (b != e && r.ptr != e && text.find_first_of("eE") != std::string::npos) {
      double d = 0;
      const auto rd = std::from_chars(b, e, d);
      const double top = std::is_unsigned_v<T> ? 18446744073709551616.0 : double(std::numeric_limits<T>::max()) + 1.0;
      if (rd.ec == std::errc() && rd.ptr == e && d >= double(std::numeric_limits<T>::min()) && d < top &&
          d == std::floor(d))
        return T(d);
    }
  }
  if (b == e || r.ec != std::errc() || r.ptr != e) throw UsageError{flag + ": " + range + ", got '" + text + "'"};
  return v;
}

// A byte count: a whole number of bytes, or a number with a unit, case as written: K, M, G, T (or
// KiB .. TiB) are powers of 1024, kB, MB, GB, TB powers of 1000 (--memory 1.5G, 800MB). The bytes
// are rounded down, after a product within 1e-9 of a whole number is taken as that number (8.2GB
// is 8,200,000,000 bytes, not the 8,199,999,999 that the double product would floor to). Refused:
// a fraction of a byte (1.5B), a count that rounds to no bytes (0.5B would read as "no budget"),
// one that 64 bits cannot hold.
uint64_t byte_count(const std::string& flag, const std::string& text, const std::string& range) {
  static const std::map<std::string, double> units = {
      {"B", 1.0},    {"K", 0x1p10},   {"KiB", 0x1p10}, {"M", 0x1p20}, {"MiB", 0x1p20}, {"G", 0x1p30}, {"GiB", 0x1p30},
      {"T", 0x1p40}, {"TiB", 0x1p40}, {"kB", 1e3},     {"MB", 1e6},   {"GB", 1e9},     {"TB", 1e12}};
  size_t cut = text.size();
  while (cut > 0 && std::isalpha(static_cast<unsigned char>(text[cut - 1]))) --cut;
  const auto unit = units.find(text.substr(cut));
  if (cut == text.size() || cut == 0 || unit == units.end()) return number<uint64_t>(flag, text, range);
  double x = 0;
  const char *b = text.data(), *e = b + cut;
  const auto r = std::from_chars(b, e, x);
  const double raw = x * unit->second, whole = std::nearbyint(raw);
  const double bytes = std::fabs(raw - whole) <= 1e-9 * std::max(1.0, whole) ? whole : std::floor(raw);
  const bool fraction_of_a_byte = unit->second == 1.0 && x != std::floor(x);
  if (r.ec != std::errc() || r.ptr != e || *b == '-' || !(bytes >= 0.0 && bytes < 18446744073709551616.0) ||
      (x > 0 && bytes < 1.0) || fraction_of_a_byte)
    throw UsageError{flag + ": " + range + ", got '" + text + "'"};
  return uint64_t(bytes);
}

// A numeric flag that sets a library option: the library's words for its range.
template <class T>
void set_option(const std::string& flag, const std::string& setting, const std::string& text, T& field) {
  if (!text.empty()) field = number<T>(flag, text, option_range(setting));
}

// "A" or "A,B,C": one value for all three, or three; false when malformed or not finite.
bool parse_triple(const std::string& text, std::array<double, 3>& out) {
  double v[3];
  char tail = 0;
  const int n = std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &tail);
  if (n == 3 && text.find_first_of(" \t") == std::string::npos) {
    out = {v[0], v[1], v[2]};
  } else if (std::sscanf(text.c_str(), "%lf%c", &v[0], &tail) == 1 && text.find_first_of(" \t,") == std::string::npos) {
    out = {v[0], v[0], v[0]};
  } else {
    return false;
  }
  return std::isfinite(out[0] + out[1] + out[2]);
}

// As above, in floats: false too where a value is beyond a float's range.
bool parse_triple(const std::string& text, std::array<float, 3>& out) {
  std::array<double, 3> d;
  if (!parse_triple(text, d)) return false;
  out = {float(d[0]), float(d[1]), float(d[2])};
  return std::isfinite(out[0] + out[1] + out[2]);
}

bool parse_direction(const std::string& text, std::array<float, 3>& out) {
  return std::count(text.begin(), text.end(), ',') == 2 && parse_triple(text, out);
}

// The light flags: --sky, --up, --sun (with --sun-diameter) and --emit.
void parse_lights(const std::string& sky, const std::string& up, const std::string& sun,
                  const std::string& sun_diameter, const std::vector<std::string>& emit, Command& cmd) {
  Options& o = cmd.solve;
  if (!sky.empty() && !parse_triple(sky, o.sky))
    throw UsageError{"--sky: expected R,G,B or one value, got '" + sky + "'"};
  if (!up.empty() && !parse_direction(up, o.up)) throw UsageError{"--up: expected X,Y,Z, got '" + up + "'"};
  // Checked with or without --sun: a value that means nothing is an error, not ignored.
  const float diameter = number<float>("--sun-diameter", sun_diameter, "must be a number from 0 to 90 (degrees)");
  if (!(diameter >= 0.f && diameter <= 90.f))
    throw UsageError{"--sun-diameter: must be a number from 0 to 90 (degrees), got '" + sun_diameter + "'"};
  if (!sun.empty()) {
    Sun s;
    const size_t colon = sun.find(':');
    if (colon == std::string::npos || !parse_direction(sun.substr(0, colon), s.direction) ||
        !parse_triple(sun.substr(colon + 1), s.irradiance))
      throw UsageError{"--sun: expected X,Y,Z:R,G,B (direction toward the sun, irradiance), got '" + sun + "'"};
    s.diameter_degrees = diameter;
    o.sun = s;
  }
  for (const std::string& e : emit) {
    const size_t eq = e.rfind('=');
    std::array<double, 3> ke;  // read as the MTL reader reads Ke, in doubles, so that 1e39 is out of range too
    if (eq == std::string::npos || eq == 0 || !parse_triple(e.substr(eq + 1), ke))
      throw UsageError{"--emit: expected NAME=R,G,B or NAME=V, got '" + e + "'"};
    // The MTL reader's rule for Ke: below a float's smallest normal, pi Ke is lost in the outputs.
    for (const double x : ke)
      if (!(x == 0 || (x >= double(FLT_MIN) && x <= kMaxRadiance)))
        throw UsageError{"--emit: the radiance must be 0 or between 1.2e-38 and 1e38 per channel, got '" + e + "'"};
    cmd.emit.emplace_back(e.substr(0, eq), std::array<float, 3>{float(ke[0]), float(ke[1]), float(ke[2])});
  }
  cmd.render.sky = o.sky;
  cmd.render.up = o.up;
}

// Levenshtein distance, for suggesting the option a misspelt one meant.
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// "unknown option '--phtons' (did you mean --photons?)" for the first argument that looks like
// a long option and is none; nothing when every one is known.
std::optional<std::string> suggest_option(const CLI::App& app, int argc, char** argv) {
  std::vector<std::string> names;
  for (const CLI::Option* o : app.get_options())
    for (const std::string& n : o->get_lnames()) names.push_back("--" + n);
  names.push_back("--help");
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--") break;
    // A long option written with one dash (-photons) is one too: CLI11 would call it and its
    // value "arguments not expected".
    const bool one_dash = a.size() > 2 && a[0] == '-' && a[1] != '-' && std::isalpha(static_cast<unsigned char>(a[1]));
    if (a.rfind("--", 0) != 0 && !one_dash) continue;
    a = a.substr(0, a.find('='));
    const std::string as_long = one_dash ? "-" + a : a;
    if (!one_dash && std::find(names.begin(), names.end(), a) != names.end()) continue;
    std::string best;
    size_t best_d = SIZE_MAX;
    for (const std::string& n : names)
      if (const size_t d = edit_distance(as_long, n); d < best_d) best_d = d, best = n;
    return "unknown option '" + a + "'" + (best_d <= 2 ? " (did you mean " + best + "?)" : std::string());
  }
  return std::nullopt;
}

// --exposure into r (when given); throws UsageError outside 1e-30 to 1e30.
void parse_exposure(const std::string& text, RenderOptions& r) {
  if (text.empty()) return;
  const std::string words = "must be a number from 1e-30 to 1e30";
  r.exposure = number<double>("--exposure", text, words);
  if (!(r.exposure >= 1e-30 && r.exposure <= 1e30)) throw UsageError{"--exposure: " + words};
}

// What --size says when it cannot be read.
std::string size_error(const std::string& size) {
  return "--size: expected WxH, each a whole number from 1 to 16384, got '" + size + "'";
}

// --size WxH into r; false when malformed or out of range.
bool parse_size(const std::string& size, RenderOptions& r) {
  const size_t x = size.find_first_of("xX");
  if (x == std::string::npos) return false;
  try {
    r.width = number<int>("--size", size.substr(0, x), "");
    r.height = number<int>("--size", size.substr(x + 1), "");
  } catch (const UsageError&) {
    return false;
  }
  return r.width >= 1 && r.height >= 1 && r.width <= 16384 && r.height <= 16384;
}

// A flag that takes one of `values`: they stand as its type in --help ({a,b}=default), and CLI11
// refuses any other. The check's own description is dropped, or --help would list them twice.
CLI::Option* one_of(CLI::Option* opt, const std::vector<std::string>& values) {
  std::string list;
  for (const std::string& v : values) list += (list.empty() ? "" : ",") + v;
  return opt->type_name("{" + list + "}")->capture_default_str()->check(CLI::IsMember(values).description(""));
}

// --camera's help, with what it is when left out.
std::string camera_help(const std::string& fallback) {
  return "Eye, target and up (each X,Y,Z) and the vertical field of view (0 to 180 degrees), in quotes: "
         "\"0,1,4;0,1,0;0,1,0;40\" (default: " +
         fallback + ")";
}

// The flags both commands take for the picture, as text until parse_view_flags reads them.
struct ViewFlags {
  std::string camera, size = "640x480", quantity = "radiosity", exposure;
};

// --exr-float, --camera, --size, --image-quantity and --exposure, with what --camera and
// --exposure mean when left out.
void add_view_flags(CLI::App& app, ViewFlags& f, bool& exr_float, const std::string& camera_default,
                    const std::string& exposure_help) {
  app.add_flag("--exr-float", exr_float, "Write the .exr image in 32-bit floats instead of half floats");
  app.add_option("--camera", f.camera, camera_help(camera_default))->type_name("EYE;TARGET;UP;FOV");
  app.add_option("--size", f.size, "Image size, each side 1 to 16384")->type_name("WxH")->capture_default_str();
  one_of(app.add_option("--image-quantity", f.quantity, "What the image shows: radiosity (B/pi) or irradiance (E/pi)"),
         {"radiosity", "irradiance"});
  app.add_option("--exposure", f.exposure, exposure_help)->type_name("NUMBER");
}

// The view flags into r; throws UsageError for --exposure or --size, OptionError("camera") as
// parse_camera does.
void parse_view_flags(const ViewFlags& f, RenderOptions& r) {
  r.irradiance = f.quantity == "irradiance";
  parse_exposure(f.exposure, r);
  if (!f.camera.empty()) r.camera = parse_camera(f.camera);
  if (!parse_size(f.size, r)) throw UsageError{size_error(f.size)};
}

int usage_error(const std::string& what) {
  std::cerr << "tpde-cl: " << what << "\nRun with --help for usage.\n";
  return 2;
}

}  // namespace

int parse_render(int argc, char** argv, RenderCommand& cmd) {
  CLI::App app{
      "tpde-cl render: renders a saved result (PLY or glTF written by tpde-cl) again, without solving. "
      "From the result's own camera it is the solve's image (glass included); textures are not in "
      "the result, so a textured surface shows its vertices' radiosity.",
      "tpde-cl render"};
  app.formatter(std::make_shared<HelpFormatter>());
  ViewFlags view;
  app.add_option("result", cmd.result, "Result: .ply, .glb or .gltf written by tpde-cl")->type_name("FILE")->required();
  app.add_option("--image", cmd.image, "Image to write, by extension: .png (8-bit sRGB) or .exr (linear)")
      ->type_name("FILE")
      ->required();
  add_view_flags(app, view, cmd.exr_float, "the result's camera, else as tpde-cl chooses one",
                 "Multiplier of radiance B/pi, 1e-30 to 1e30 (default: from the result's camera, the exposure of "
                 "the solve's image; else automatic, from what the view sees)");
  app.add_flag("-q,--quiet", cmd.quiet, "No progress or summary on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return usage_error(suggest_option(app, argc, argv).value_or(e.what()));
  }
  cmd.render.progress = !cmd.quiet;
  try {
    parse_view_flags(view, cmd.render);
    cmd.image_format = image_format_of(cmd.image);
  } catch (const UsageError& e) {
    return usage_error(e.what);
  } catch (const OptionError& e) {
    return usage_error("--camera: " + std::string(e.what()));
  } catch (const std::invalid_argument& e) {
    return usage_error(std::string("--image: ") + e.what());
  }
  cmd.render.linear = cmd.image_format == ImageFormat::Exr;
  return -1;
}

namespace {

// parse and parse_flags: `throwing` reports a usage error as ArgumentError instead of on stderr.
int parse_command(int argc, char** argv, Command& cmd, bool throwing) {
  auto fail = [&](const std::string& what) {
    if (throwing) throw ArgumentError(what);
    return usage_error(what);
  };
  CLI::App app{
      "tpde-cl: radiosity of diffuse scenes by density estimation on the tangent plane (photon paths traced "
      "with Embree, disc crossings counted per mesh vertex on the CPU or an OpenCL device). Irradiance and "
      "radiosity are in W/m^2 per channel, scene units.\n"
      "To render a saved result again without solving: tpde-cl render RESULT --image F (--help there).",
      "tpde-cl"};
  app.formatter(std::make_shared<HelpFormatter>());
  Options& o = cmd.solve;
  std::string device = "auto", estimator = "tpde", sampler = o.sampler == Sampler::Sobol ? "sobol" : "random",
              radius_rule = o.radius_rule == RadiusRule::Pilot ? "pilot" : "sphere";
  ViewFlags view;
  // Numeric flags are read as text and converted by number(): CLI11 2.1 wraps 2^64 to 2^64 - 1 and
  // lets nan through its range checks.
  std::string photons = "1000000", radius, seed = "1", passes = "1", replicates = std::to_string(o.replicates),
              max_edge, crease = "30", bounces = "64";
  std::string pretest = o.plucker ? "plucker" : "exact";
  std::string direct = o.direct == Direct::Rays ? "rays" : "photons", direct_samples = std::to_string(o.direct_samples);
  std::string threads, patches, slabs, tile, memory, target_error, time_limit, refine = "auto", max_vertices;
  std::string sky, up, sun, sun_diameter = "0.53";
  std::vector<std::string> emit;
  bool no_concave = false, no_boundary = false, no_crease = false, no_fit = false, no_contact = false;
  app.add_option("scene", cmd.scene,
                 "Scene: Wavefront OBJ (MTL: Kd reflectance, Ke emitted radiance) or glTF 2.0 (.gltf, .glb)")
      ->type_name("FILE");
  app.add_option("--device", device,
                 "cpu | pocl | opencl | opencl:P:D | auto (the first GPU or accelerator OpenCL device, else cpu)")
      ->type_name("DEVICE")
      ->capture_default_str();
  app.add_flag("--list-devices", cmd.list_devices, "List OpenCL platforms and devices, then exit");
  one_of(app.add_option("--estimator", estimator,
                        "tpde (discs crossed by photon paths) or photonmap (impacts in a sphere, for comparison)"),
         {"tpde", "photonmap"});
  one_of(app.add_option(
             "--sampler", sampler,
             "sobol (the first draws of each photon from a scrambled Sobol sequence) or random (pseudo-random)"),
         {"sobol", "random"});
  app.add_option("--photons", photons, "Photons to trace (1 to 2^64-1; 1e6, 4M, 2.5k: counts take k, M, G, T)")
      ->type_name("COUNT")
      ->capture_default_str();
  app.add_option("--radius", radius,
                 "Disc radius in scene units at every vertex, 1e-18 to 1e18 (default: one per vertex, by "
                 "--radius-rule)")
      ->type_name("LENGTH");
  one_of(
      app.add_option("--radius-rule", radius_rule,
                     "Without --radius: pilot (each vertex's radius from the first photons: the least noise plus "
                     "smoothing bias, from 1/4 to 5 times the sphere rule's) or sphere (0.038 R (photons / 1e6)^(-1/6) "
                     "everywhere, R the bounding-sphere radius)"),
      {"pilot", "sphere"});
  one_of(app.add_option("--direct", direct,
                        "rays: the direct light by shadow rays at every vertex, the discs counting only light after a "
                        "diffuse bounce; photons: everything from the discs (the paper)"),
         {"rays", "photons"});
  app.add_option(
         "--direct-samples", direct_samples,
         "With --direct rays: shadow-ray samples per vertex side, at least (1 to 1048576; up to 8x where noisy)")
      ->type_name("COUNT")
      ->capture_default_str();
  app.add_option("--seed", seed, "Random seed (0 to 2^64-1); the same seed gives the same output")
      ->type_name("COUNT")
      ->capture_default_str();
  app.add_option("--passes", passes, "Trace and estimate in this many passes, whose sums add up (1 to --photons)")
      ->type_name("COUNT")
      ->capture_default_str();
  app.add_option("--replicates", replicates,
                 "Sobol photons: at least this many passes, each scrambled independently, whose spread gives the "
                 "error bars (1 to 4096; 1: one scramble, bars too wide)")
      ->type_name("COUNT")
      ->capture_default_str();
  app.add_option("--target-error", target_error,
                 "Trace rounds of --photons until the relative error (noise and disc bias, RMS by area) is at most "
                 "this (1e-6 to 1, e.g. 0.02 for 2%; default: one round); stops sooner, saying so, where bias and "
                 "shadow-ray noise alone exceed it")
      ->type_name("FRACTION");
  app.add_option("--time-limit", time_limit,
                 "Trace rounds of --photons while another round fits in this time (0.001 to 1e9 seconds; default: "
                 "no limit); with --target-error, whichever comes first")
      ->type_name("SECONDS");
  app.add_option("--max-edge", max_edge,
                 "Refine the output mesh until every edge is at most this long (1e-18 to 1e18 scene units; "
                 "default: no limit)")
      ->type_name("LENGTH");
  one_of(app.add_option("--refine", refine,
                        "auto: after a first estimate, split triangles where the light changes and estimate the new "
                        "vertices from the same photons; none: keep the mesh as loaded (and --max-edge)"),
         {"auto", "none"});
  app.add_option("--max-vertices", max_vertices,
                 "Budget of sample vertices for --refine auto, 1 to 2^32-1 (default 500000)")
      ->type_name("COUNT");
  app.add_option("--crease-angle", crease, "Split vertex normals where faces differ by more (0 to 180 degrees)")
      ->type_name("DEGREES")
      ->capture_default_str();
  app.add_option("--max-bounces", bounces, "Safety cap on a photon's bounces (1 to 2^64-1)")
      ->type_name("COUNT")
      ->capture_default_str();
  app.add_option("--threads", threads, "Worker threads, 1 to 4096 (default: all cores)")->type_name("COUNT");
  app.add_option(
         "-o,--output", cmd.output,
         "Output mesh, by extension: .ply, .glb or .gltf (default: SCENE's name with .ply, in the current folder)")
      ->type_name("FILE");
  app.add_option("--stats", cmd.stats, "Write run statistics as JSON (default: none)")->type_name("FILE");
  app.add_flag("--ascii", cmd.ascii, "Write ASCII PLY instead of binary little-endian");
  app.add_option("--image", cmd.image,
                 "Also render the solution (default: no image), by extension: .png (8-bit sRGB) or .exr (linear, "
                 "half floats)")
      ->type_name("FILE");
  add_view_flags(app, view, cmd.exr_float, "the scene's tpde-camera comment, else framing it",
                 "Multiplier of radiance B/pi for the image and the vertex colours, 1e-30 to 1e30 (default: "
                 "automatic, the image's from what its view sees, the colours' from the surfaces' area)");
  app.add_option("--sky", sky,
                 "Uniform sky radiance (or one value for grey) over the hemisphere around --up, W/(m^2 sr), each "
                 "finite and 0 or more (default: none)")
      ->type_name("R,G,B");
  app.add_option("--up", up, "The zenith of --sky, any non-zero direction")->type_name("X,Y,Z")->default_str("0,1,0");
  app.add_option("--sun", sun,
                 "A sun: the direction toward it (non-zero), and its irradiance on a surface facing it, W/m^2, each "
                 "finite and 0 or more (or one value for grey; default: none)")
      ->type_name("X,Y,Z:R,G,B");
  app.add_option("--sun-diameter", sun_diameter, "Angular diameter of the sun, 0 to 90 degrees")
      ->type_name("DEGREES")
      ->capture_default_str();
  app.add_option("--emit", emit,
                 "Material NAME emits this radiance (or one value for grey), W/(m^2 sr), each 0 or 1.2e-38 to 1e38, "
                 "as its Ke would; repeatable (default: the materials' own Ke)")
      ->type_name("NAME=R,G,B")
      ->allow_extra_args(false);
  one_of(app.add_option("--pretest", pretest,
                        "exact (the disc test on every candidate segment) or plucker (first the paper's Plücker test "
                        "against a triangle around the disc, skipping 8 segments at a time that miss it); the same "
                        "results"),
         {"exact", "plucker"});
  app.add_flag("--no-concave-fix", no_concave,
               "Turn off the concave-mesh correction (paper 3.6.1): segments then count only up to their first hit, so "
               "the inside of a concave mesh (a sphere seen from inside) reads dark");
  app.add_flag("--no-boundary-fix", no_boundary,
               "Turn off the unreachable-region correction (paper 3.6.2): every crossing then takes the whole disc's "
               "area, so discs cut by a surface read low");
  app.add_flag("--no-crease-fix", no_crease,
               "Turn off the crease correction: discs are then not clipped to the free space where surfaces meet, so "
               "edges and corners read low (paper fig. 14)");
  app.add_flag("--no-moment-fit", no_fit,
               "Turn off the local-linear fit at clipped discs: they then read the mean over their free region, "
               "not the value at the vertex, so vertices on a crease read high where the light falls off");
  app.add_flag("--no-contact-split", no_contact,
               "Do not split the mesh along contact lines (where a box stands on a floor, a wall meets it): "
               "triangles spanning a contact then draw a bright or dark band there");
  app.add_flag("--one-sided", o.one_sided,
               "Count crossings from the front of each disc only, as the paper (default: both sides of every mesh "
               "photons reach from behind)");
  app.add_flag("--two-sided-emitters", o.two_sided_emitters,
               "Emitters emit from both sides of their faces (default: along the counter-clockwise normal only)");
  app.add_option("--patches", patches, "Direction patches per cube-face edge, 1 to 64 (default: from radius and rays)")
      ->type_name("COUNT");
  app.add_option("--slabs", slabs, "Depth slabs per direction patch, 1 to 64 (default: chosen, 8 today)")
      ->type_name("COUNT");
  app.add_option("--tile-size", tile,
                 "Vertices per tile, 1 to 4096 (default: 256 on the CPU path and on an OpenCL CPU device such as PoCL, "
                 "fewer where a thread would get under 8 tiles; 64 on other OpenCL devices). A vertex's sums do not "
                 "depend on its tile")
      ->type_name("COUNT");
  app.add_option("--memory", memory,
                 "Memory budget for the whole run, in bytes or with a unit (1.5G, 800M; K M G T count in 1024s, "
                 "kB MB GB TB in 1000s): passes are chosen to fit it (from a pilot trace), "
                 "or the run is refused before it starts; OpenCL rays go in chunks within it (default: passes "
                 "planned for 1 GiB, or the machine's memory for a scene that needs more as loaded; --max-edge and the "
                 "refinement are held to it too)")
      ->type_name("BYTES");
  app.add_flag("-q,--quiet", cmd.quiet, "No progress or summary on stderr");
  app.set_version_flag("--version", std::string("tpde-cl ") + TPDE_VERSION);
  // --help in groups, as README's tables read.
  const std::pair<const char*, std::vector<const char*>> groups[] = {
      {"Photons and the estimate",
       {"--photons", "--seed", "--passes", "--replicates", "--target-error", "--time-limit", "--radius",
        "--radius-rule", "--direct", "--direct-samples", "--estimator", "--sampler", "--max-bounces", "--pretest"}},
      {"Mesh", {"--refine", "--max-edge", "--max-vertices", "--crease-angle"}},
      {"Light", {"--sky", "--up", "--sun", "--sun-diameter", "--emit", "--two-sided-emitters"}},
      {"Outputs",
       {"--output", "--stats", "--ascii", "--image", "--exr-float", "--camera", "--size", "--image-quantity",
        "--exposure", "--quiet"}},
      {"Device and memory", {"--device", "--list-devices", "--threads", "--memory"}},
      {"The paper's estimator and its corrections",
       {"--one-sided", "--no-concave-fix", "--no-boundary-fix", "--no-crease-fix", "--no-moment-fit",
        "--no-contact-split"}},
      {"Tuning", {"--patches", "--slabs", "--tile-size"}}};
  for (const auto& [group, names] : groups)
    for (const char* name : names)
      if (CLI::Option* opt = app.get_option_no_throw(name)) opt->group(group);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return throwing ? fail("--help: not a setting") : app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return throwing ? fail("--help-all: not a setting") : app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return throwing ? fail("--version: not a setting") : app.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail(suggest_option(app, argc, argv).value_or(e.what()));
  }
  o.plucker = pretest == "plucker";
  o.progress = !cmd.quiet;
  o.concave_fix = !no_concave;
  o.boundary_fix = !no_boundary;
  o.crease_fix = !no_crease;
  o.moment_fit = !no_fit;
  o.contact_split = !no_contact;
  o.refine = refine == "auto" ? Refine::Auto : Refine::None;
  o.estimator = estimator == "photonmap" ? EstimatorKind::PhotonMap : EstimatorKind::Tpde;
  o.sampler = sampler == "sobol" ? Sampler::Sobol : Sampler::Random;
  o.radius_rule = radius_rule == "pilot" ? RadiusRule::Pilot : RadiusRule::Sphere;
  o.direct = direct == "rays" ? Direct::Rays : Direct::Photons;
  cmd.render.progress = !cmd.quiet;
  try {
    set_option("--photons", "photons", photons, o.photons);
    set_option("--radius", "radius", radius, o.radius);
    set_option("--seed", "seed", seed, o.seed);
    set_option("--passes", "passes", passes, o.passes);
    set_option("--replicates", "replicates", replicates, o.replicates);
    set_option("--target-error", "target_error", target_error, o.target_error);
    set_option("--time-limit", "time_limit", time_limit, o.time_limit);
    if (!target_error.empty() && o.target_error == 0)
      throw UsageError{"--target-error: " + option_range("target_error")};
    if (!time_limit.empty() && o.time_limit == 0) throw UsageError{"--time-limit: " + option_range("time_limit")};
    set_option("--max-edge", "max_edge", max_edge, o.max_edge);
    set_option("--crease-angle", "crease_degrees", crease, o.crease_degrees);
    set_option("--max-bounces", "max_bounces", bounces, o.max_bounces);
    set_option("--direct-samples", "direct_samples", direct_samples, o.direct_samples);
    set_option("--patches", "patches_per_face", patches, o.patches_per_face);
    set_option("--slabs", "slabs", slabs, o.slabs);
    set_option("--tile-size", "tile_size", tile, o.tile_size);
    if (!memory.empty()) o.memory = byte_count("--memory", memory, option_range("memory"));
    set_option("--max-vertices", "max_vertices", max_vertices, o.max_vertices);
    if (!max_vertices.empty() && o.max_vertices == 0)
      throw UsageError{"--max-vertices: must be a whole number from 1 to 4294967295"};
    // 0 means "chosen" only when the flag is left out.
    if (!patches.empty() && o.patches_per_face == 0) throw UsageError{"--patches: must be a whole number from 1 to 64"};
    if (!slabs.empty() && o.slabs == 0) throw UsageError{"--slabs: must be a whole number from 1 to 64"};
    if (!tile.empty() && o.tile_size == 0) throw UsageError{"--tile-size: must be a whole number from 1 to 4096"};
    if (!radius.empty() && o.radius == 0)
      throw UsageError{"--radius: must be a length from 1e-18 to 1e18 scene units (leave it out for the default)"};
    if (!max_edge.empty() && o.max_edge == 0)
      throw UsageError{"--max-edge: must be a length from 1e-18 to 1e18 scene units"};
    if (!threads.empty()) {
      cmd.threads = number<int>("--threads", threads, "must be a whole number from 1 to 4096");
      if (cmd.threads < 1 || cmd.threads > 4096) throw UsageError{"--threads: must be a whole number from 1 to 4096"};
    }
    o.device = DeviceSpec::parse(device);
    parse_view_flags(view, cmd.render);
    parse_lights(sky, up, sun, sun_diameter, emit, cmd);
    // A diameter with no sun to give it would be ignored: refused, as every ignored value is.
    if (app.count("--sun-diameter") && sun.empty())
      throw UsageError{"--sun-diameter: needs --sun (it sizes the sun's disc)"};
    validate(o);
  } catch (const UsageError& e) {
    return fail(e.what);
  } catch (const OptionError& e) {
    return fail(flag_of(e.setting()) + ": " + e.what());
  }
  try {
    cmd.mesh_format = mesh_format_of(cmd.output);
  } catch (const std::invalid_argument& e) {
    return fail(std::string("--output: ") + e.what());
  }
  try {
    cmd.image_format = image_format_of(cmd.image);
  } catch (const std::invalid_argument& e) {
    return fail(std::string("--image: ") + e.what());
  }
  if (!cmd.image.empty()) {
    o.image_pixels = uint64_t(cmd.render.width) * uint64_t(cmd.render.height);
    // EXR: the linear floats, and their encoding (half or float) held whole before the commit.
    if (cmd.image_format == ImageFormat::Exr) o.image_bytes_per_pixel = 12 + (cmd.exr_float ? 12 : 6);
    cmd.render.linear = cmd.image_format == ImageFormat::Exr;
  }
  if (!throwing && !cmd.list_devices && cmd.scene.empty()) return fail("a scene file is required");
  return -1;
}

}  // namespace

int parse(int argc, char** argv, Command& cmd) { return parse_command(argc, argv, cmd, false); }

void parse_flags(const std::vector<std::string>& args, Command& cmd) {
  std::vector<std::string> words{"tpde"};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  parse_command(int(argv.size()), argv.data(), cmd, true);
}

}  // namespace tpde::cli
