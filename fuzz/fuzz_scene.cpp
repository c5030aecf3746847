// libFuzzer harness: arbitrary bytes as a scene and, optionally, its MTL file and a command line,
// through the loader, tpde-cl's option parsing and a tiny run of the whole CPU pipeline (and a
// small render when the command line asks for an image). The input is split at lines
// "%%MTL" and "%%ARGS": OBJ text, then MTL text (else a fixed MTL), then tpde-cl's arguments,
// separated by whitespace (else the defaults). Anything but a clean refusal (InputError,
// OptionError or another std::invalid_argument, or a std::runtime_error from the solve or the
// outputs: what the scene and options cannot do together), or a finite, complete solution, is a
// bug. Nothing is written but the scene files: output paths on the command line are checked, not
// written; sizes that only cost time are clamped (photons, patches, slabs, image, refinement
// and its vertex budget).
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <tpde/tpde.h>

#include "fuzz_util.h"

#include "apps/cli_options.h"
#include "apps/output_paths.h"

namespace {

const char* kDefaultMtl = "newmtl lamp\nKd 0.2 0.2 0.2\nKe 3 3 3\nnewmtl w\nKd 0.7 0.6 0.5\n";

std::string dir() { return tpde::fuzz::scratch_dir("scene"); }

// The part of `text` after the line `marker` (up to the next marker), and whether it was there.
bool part(const std::string& text, const std::string& marker, std::string* out) {
  const std::string tag = "\n" + marker + "\n";
  const size_t at = text.find(tag);
  if (at == std::string::npos) return false;
  const size_t begin = at + tag.size();
  size_t end = text.size();
  for (const char* other : {"\n%%MTL\n", "\n%%ARGS\n"}) {
    const size_t o = text.find(other, begin);
    if (o != std::string::npos) end = std::min(end, o);
  }
  *out = text.substr(begin, end - begin);
  return true;
}

void write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

// tpde-cl's option parsing, quietly (its usage errors go to stderr and would flood the log).
int parse_quietly(std::vector<std::string>& args, tpde::cli::Command& cmd) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  std::ostringstream sink;
  std::streambuf* out = std::cout.rdbuf(sink.rdbuf());
  std::streambuf* err = std::cerr.rdbuf(sink.rdbuf());
  const int status = tpde::cli::parse(int(argv.size()), argv.data(), cmd);
  std::cout.rdbuf(out);
  std::cerr.rdbuf(err);
  return status;
}

void check_solution(const tpde::Solution& s) {
  for (const auto& e : s.irradiance)
    for (double x : e)
      if (!std::isfinite(x) || x < 0) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::string obj = input, mtl = kDefaultMtl, args_text;
  for (const char* marker : {"\n%%MTL\n", "\n%%ARGS\n"}) {
    const size_t at = obj.find(marker);
    if (at != std::string::npos) obj.resize(at);
  }
  part(input, "%%MTL", &mtl);
  const bool has_args = part(input, "%%ARGS", &args_text);
  const std::string path = dir() + "/f.obj";
  write(path, obj);
  write(dir() + "/f.mtl", mtl);

  tpde::cli::Command cmd;
  std::vector<std::string> args = {"tpde-cl"};
  std::istringstream words(args_text);
  for (std::string w; words >> w && args.size() < 64;) args.push_back(w);
  args.push_back(path);
  if (has_args && parse_quietly(args, cmd) >= 0) return 0;  // a usage error, --help or --version
  tpde::Options& o = cmd.solve;
  o.device = tpde::DeviceSpec::parse("cpu");
  o.progress = false;
  o.photons = std::min<uint64_t>(o.photons, 100);
  o.passes = std::min<uint64_t>(o.passes, o.photons);
  o.patches_per_face = std::min(o.patches_per_face, 8);
  o.slabs = std::min(o.slabs, 8);
  // The refinement follows the light's edges down to its budget: a box lit through a gap made
  // 19,000 vertices from 114, 0.8 s plain and over the 20 s timeout instrumented.
  if (o.max_vertices == 0 || o.max_vertices > 2000) o.max_vertices = 2000;
  cmd.render.width = std::min(cmd.render.width, 32);
  cmd.render.height = std::min(cmd.render.height, 32);
  cmd.render.progress = false;
  try {
    tpde::LoadResult lr = tpde::load_obj(path);
    if (lr.scene.triangles.size() > 2000) return 0;  // keep each input fast
    // Refinement to at most ~20 times the scene's size per edge: a few thousand vertices.
    if (o.max_edge > 0) o.max_edge = std::max(o.max_edge, 0.05 * double(lr.scene.radius));
    tpde::cli::check_output_paths({{"--output", cmd.output}, {"--image", cmd.image}, {"--stats", cmd.stats}},
                                  lr.inputs);
    const bool image = !cmd.image.empty();
    if (image) tpde::check_camera(lr.scene, cmd.render.camera ? *cmd.render.camera : tpde::default_camera(lr.scene));
    o.image_pixels = image ? uint64_t(cmd.render.width) * uint64_t(cmd.render.height) : 0;
    tpde::Solution s;
    try {
      s = tpde::solve(lr.scene, o);
    } catch (const tpde::OptionError&) {
      std::abort();  // the command line was accepted: the library must accept it too
    }
    check_solution(s);
    std::ostringstream ply;
    tpde::write_ply(ply, lr.scene, s, cmd.ascii);
    if (image) {
      const tpde::Image img = tpde::render_image(lr.scene, s, cmd.render);
      const size_t values = size_t(img.width) * size_t(img.height) * 3;
      if ((cmd.render.linear ? img.linear.size() : img.rgb.size()) != values) std::abort();
    }
  } catch (const tpde::InputError&) {
  } catch (const std::invalid_argument&) {  // OptionError (the camera), output path errors below
  } catch (const tpde::cli::OutputPathError&) {
  } catch (const std::runtime_error&) {  // what the scene and options cannot do together (memory, ...)
  }
  return 0;
}
