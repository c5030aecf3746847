// tpde-cl's command lines, parsed from the flag entries (apps/option_table.h): the checks that
// join flags, and the outputs' formats.
#include "apps/cli_options.h"

#include "apps/help_formatter.h"
#include "apps/option_table.h"
#include "apps/value_parsers.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <vector>

#include <tpde/version.h>

namespace tpde::cli {

std::string flag_of(const std::string& setting) {
  for (const auto& f : solve_flags())
    if (f.setting == setting) return f.flag();
  return "--" + setting;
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

// CLI11 runs the values' readers before it answers --help and --version: a bad value beside
// either still gets the help or the version, as when values were read after the parse.
void parse_or_help(CLI::App& app, int argc, char** argv, const std::string& version) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::Error&) {
    throw;
  } catch (...) {
    if (app.get_help_ptr() && app.get_help_ptr()->count()) throw CLI::CallForHelp();
    if (app.get_version_ptr() && app.get_version_ptr()->count()) throw CLI::CallForVersion(version, 0);
    throw;
  }
}

int usage_error(const std::string& what) {
  std::cerr << "tpde-cl: " << what << "\nRun with --help for usage.\n";
  return 2;
}

}  // namespace

namespace {

// A subcommand's arguments into `app`: -1 to go on, else the exit status after --help or a usage
// error (reported on stderr).
int parse_subcommand(CLI::App& app, int argc, char** argv) {
  try {
    parse_or_help(app, argc, argv, "");
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return usage_error(suggest_option(app, argc, argv).value_or(e.what()));
  } catch (const UsageError& e) {
    return usage_error(e.what);
  }
  return -1;
}

}  // namespace

int parse_render(int argc, char** argv, RenderCommand& cmd) {
  CLI::App app{
      "tpde-cl render: renders a saved result (PLY or glTF written by tpde-cl) again, without solving. "
      "From the result's own camera it is the solve's image (glass included); textures are not in "
      "the result, so a textured surface shows its vertices' radiosity.",
      "tpde-cl render"};
  app.formatter(std::make_shared<HelpFormatter>());
  RenderTarget t;
  app.add_option("result", t.cmd.result, "Result: .ply, .glb or .gltf written by tpde-cl")
      ->type_name("FILE")
      ->required();
  declare(app, render_flags(), t);
  app.get_option("--image")->required();
  if (const int status = parse_subcommand(app, argc, argv); status >= 0) return status;
  try {
    t.cmd.image_format = image_format_of(t.cmd.image);
  } catch (const std::invalid_argument& e) {
    return usage_error(std::string("--image: ") + e.what());
  }
  t.cmd.render.linear = t.cmd.image_format == ImageFormat::Exr;
  cmd = std::move(t.cmd);
  return -1;
}

int parse_relight(int argc, char** argv, RelightCommand& cmd) {
  CLI::App app{
      "tpde-cl relight: re-mixes the light groups of a result solved with --groups (a PLY or glTF written by "
      "tpde-cl), "
      "without solving: each group's light is scaled by --scale and --tint, and the total is their sum.",
      "tpde-cl relight"};
  app.formatter(std::make_shared<HelpFormatter>());
  RelightTarget t;
  t.cmd.render.progress = true;
  app.add_option("result", t.cmd.result, "Result: a .ply, .glb or .gltf written by tpde-cl with --groups")
      ->type_name("FILE")
      ->required();
  declare(app, relight_flags(), t);
  app.get_option("--output")->required();
  if (const int status = parse_subcommand(app, argc, argv); status >= 0) return status;
  if (lower_extension(t.cmd.output) != ".ply")
    return usage_error("--output: relight writes a .ply (which keeps the groups), got '" + t.cmd.output + "'");
  try {
    if (!t.cmd.image.empty()) t.cmd.image_format = image_format_of(t.cmd.image);
  } catch (const std::invalid_argument& e) {
    return usage_error(std::string("--image: ") + e.what());
  }
  t.cmd.render.linear = t.cmd.image_format == ImageFormat::Exr;
  cmd = std::move(t.cmd);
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
      "To render a saved result again without solving: tpde-cl render RESULT --image F; to re-mix the light groups "
      "of one solved with --groups: tpde-cl relight RESULT --scale GROUP=K -o OUT.ply (--help there).",
      "tpde-cl"};
  app.formatter(std::make_shared<HelpFormatter>());
  SolveTarget t;
  Command& c = t.cmd;
  Options& o = c.solve;
  app.add_option("scene", c.scene,
                 "Scene: Wavefront OBJ (MTL: Kd reflectance, Ke emitted radiance) or glTF 2.0 (.gltf, .glb)")
      ->type_name("FILE");
  declare(app, solve_flags(), t);
  const std::string version = std::string("tpde-cl ") + TPDE_VERSION;
  app.set_version_flag("--version", version);
  try {
    parse_or_help(app, argc, argv, version);
    // A diameter with no sun to give it would be ignored: refused, as every ignored value is.
    if (app.count("--sun-diameter") && !o.sun)
      throw UsageError{"--sun-diameter: needs --sun (it sizes the sun's disc)"};
    if (o.sun) o.sun->diameter_degrees = t.sun_diameter;
    // Refused before the solve rather than after it, when the image is made.
    if (c.render.quantity == RenderOptions::Quantity::Direction && !o.sh)
      throw UsageError{"--image-quantity: direction needs --sh (the spherical harmonics it shows)"};
    validate(o);
  } catch (const CLI::CallForHelp& e) {
    return throwing ? fail("--help: not a setting") : app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return throwing ? fail("--help-all: not a setting") : app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return throwing ? fail("--version: not a setting") : app.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail(suggest_option(app, argc, argv).value_or(e.what()));
  } catch (const UsageError& e) {
    return fail(e.what);
  } catch (const OptionError& e) {
    return fail(flag_of(e.setting()) + ": " + e.what());
  }
  try {
    c.mesh_format = mesh_format_of(c.output);
  } catch (const std::invalid_argument& e) {
    return fail(std::string("--output: ") + e.what());
  }
  try {
    c.image_format = image_format_of(c.image);
  } catch (const std::invalid_argument& e) {
    return fail(std::string("--image: ") + e.what());
  }
  if (!c.image.empty()) {
    o.image_pixels = uint64_t(c.render.width) * uint64_t(c.render.height);
    // EXR: the linear floats, and their encoding (half or float) held whole before the commit.
    if (c.image_format == ImageFormat::Exr) o.image_bytes_per_pixel = 12 + (c.exr_float ? 12 : 6);
    c.render.linear = c.image_format == ImageFormat::Exr;
  }
  if (!throwing && !c.list_devices && c.scene.empty()) return fail("a scene file is required");
  cmd = std::move(c);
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
