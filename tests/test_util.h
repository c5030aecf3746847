// Helpers shared by the tests: scratch folders, writing small files, loading generated scenes.
#pragma once
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <tpde/devices.h>
#include <tpde/load.h>
#include <tpde/solution.h>

#include "common/vec.h"

// Skips an OpenCL test where PoCL is absent, except under TPDE_REQUIRE_OPENCL (set by
// scripts/test.sh, which installs PoCL), where its absence is a failure.
#define TPDE_SKIP_WITHOUT_POCL()                                                                      \
  do {                                                                                                \
    if (!::tpde::pocl_available()) {                                                                  \
      if (::tpde::test::opencl_required()) FAIL() << "TPDE_REQUIRE_OPENCL is set but PoCL is absent"; \
      GTEST_SKIP() << "no PoCL platform";                                                             \
    }                                                                                                 \
  } while (0)

// Skips a test whose ../shared scene is absent (an empty path or a missing file), except under
// TPDE_REQUIRE_SHARED (set by .ci/run, which runs with ../shared beside the clone), where it fails.
#define TPDE_SKIP_WITHOUT_SHARED(path)                                                                                \
  do {                                                                                                                \
    const std::string tpde_shared_path_ = (path);                                                                     \
    if (tpde_shared_path_.empty() || !std::filesystem::exists(tpde_shared_path_)) {                                   \
      if (std::getenv("TPDE_REQUIRE_SHARED")) FAIL() << "TPDE_REQUIRE_SHARED is set but a ../shared scene is absent"; \
      GTEST_SKIP() << "../shared/scenes not present";                                                                 \
    }                                                                                                                 \
  } while (0)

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

inline bool opencl_required() { return std::getenv("TPDE_REQUIRE_OPENCL") != nullptr; }

// A random unit vector, uniform over the sphere (a normalized Gaussian triple).
inline float3 random_unit(std::mt19937& g) {
  std::normal_distribution<float> N;
  return normalize(float3{N(g), N(g), N(g)});
}

// Loads an OBJ and solves it on the CPU with the given photons and radius (tweak adjusts the
// other options), every bounce from the discs (--direct photons), on the mesh as written: the
// exact-scene checks count the disc estimator's crossings against the photon counts.
inline Solution solve_obj(const std::string& obj, uint64_t photons, float radius, void (*tweak)(Options&) = nullptr,
                          int passes = 1) {
  LoadResult lr = load_obj(obj);
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.photons = photons;
  o.radius = radius;
  o.passes = passes;
  o.direct = Direct::Photons;
  o.refine = Refine::None;  // the exact answers are of the mesh as written
  if (tweak) tweak(o);
  return solve(lr.scene, o);
}
inline std::string source_dir() { return TPDE_SOURCE_DIR; }

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// What a command run through the shell gave: its exit status (-1 when killed) and its stdout and
// stderr together.
struct CliOutcome {
  int status;
  std::string output;
};
// A command line through the shell: its exit status (-1 when killed) and its output, stderr included.
inline CliOutcome run_shell(const std::string& command) {
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

// tpde-cl run through the shell with `args`.
// tpde-cl run through the shell with `args`.
inline CliOutcome run_cli(const std::string& args) { return run_shell(std::string(TPDE_CLI) + " " + args); }

// tpde-cl started with `args`, its stdout and stderr into `log`, not waited for (its pid).
inline pid_t spawn_cli(const std::vector<std::string>& args, const std::filesystem::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (!freopen(log.c_str(), "w", stderr) || !freopen(log.c_str(), "a", stdout)) _exit(126);
    std::vector<char*> argv{const_cast<char*>(TPDE_CLI)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(TPDE_CLI, argv.data());
    _exit(127);
  }
  return pid;
}

}  // namespace tpde::test
