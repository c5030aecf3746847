// The tpde-cl command line: what its two commands fill in (Options, RenderOptions and the
// outputs) and the flag that names a library setting in messages. The flags themselves are
// entries of apps/solve_flags.cpp.
#pragma once
#include <array>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <tpde/options.h>
#include <tpde/output.h>

namespace tpde::cli {

// The writers, chosen by the output's extension (a name without one, such as /dev/stdout, takes
// the first).
enum class MeshFormat { Ply, Glb, Gltf };
enum class ImageFormat { Png, Exr };

struct Command {
  std::string scene, output, stats, image;
  MeshFormat mesh_format = MeshFormat::Ply;
  ImageFormat image_format = ImageFormat::Png;
  bool ascii = false, list_devices = false, quiet = false, exr_float = false;
  int threads = 0;
  Options solve;
  RenderOptions render;
  std::vector<std::pair<std::string, std::array<float, 3>>> emit;  // --emit NAME=R,G,B, in order
};

// `tpde-cl render RESULT --image F [--camera] [--size] [--exposure] [--image-quantity]
// [--exr-float] [-q]`: a saved result (PLY or glTF) rendered again without solving.
struct RenderCommand {
  std::string result, image;
  ImageFormat image_format = ImageFormat::Png;
  bool exr_float = false, quiet = false;
  RenderOptions render;
};
// As parse, for argv after "render" (argv[0] is "render").
int parse_render(int argc, char** argv, RenderCommand& cmd);

// `tpde-cl relight RESULT --scale G=k --tint G=R,G,B -o OUT [--image F ...]`: a saved result's
// light groups re-mixed (tpde/relight.h) into a new result, and rendered where --image asks.
struct RelightCommand {
  std::string result, output, image;
  ImageFormat image_format = ImageFormat::Png;
  bool exr_float = false, quiet = false;
  RenderOptions render;
  std::vector<std::pair<std::string, std::array<double, 3>>> factors;  // --scale and --tint, in order
};
// As parse, for argv after "relight" (argv[0] is "relight").
int parse_relight(int argc, char** argv, RelightCommand& cmd);

// Fills `cmd` from argv. Returns -1 to go on, or the exit status when the process should stop
// (0 after --help or --version, 2 after a usage error, reported on stderr).
int parse(int argc, char** argv, Command& cmd);

// A usage error in words ("--photons: must be a whole number from 1 to ..."), for callers that
// report it their own way (the Python module's ValueError).
class ArgumentError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};
// As parse, from flags alone (no program name; the scene optional): throws ArgumentError where
// parse would print a usage error, --help and --version included.
void parse_flags(const std::vector<std::string>& args, Command& cmd);

// The writer a path's extension names (case-insensitive); throws std::invalid_argument with the
// accepted extensions in words for any other.
MeshFormat mesh_format_of(const std::string& path);
ImageFormat image_format_of(const std::string& path);

// The command-line flag of a library setting ("photons" -> "--photons").
std::string flag_of(const std::string& setting);

}  // namespace tpde::cli
