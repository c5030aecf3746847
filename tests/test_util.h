// Helpers shared by the tests: scratch folders, writing small files, loading generated scenes.
#pragma once
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "obj_loader.h"
#include "pipeline.h"

namespace tpde::test {

inline std::filesystem::path scratch_dir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("tpde-test-" + std::to_string(getpid()) + "-" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

inline std::string write_file(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

inline std::string shared_dir() { return TPDE_SHARED_DIR; }

// Loads an OBJ and solves it on the CPU with the given photons and radius (tweak adjusts the
// other options).
inline Solution solve_obj(const std::string& obj, uint64_t photons, float radius, void (*tweak)(Options&) = nullptr,
                          int passes = 1) {
  LoadResult lr = load_obj(obj);
  Options o;
  o.device = "cpu";
  o.photons = photons;
  o.radius = radius;
  o.passes = passes;
  if (tweak) tweak(o);
  return solve(lr.scene, o);
}
inline std::string source_dir() { return TPDE_SOURCE_DIR; }

}  // namespace tpde::test
