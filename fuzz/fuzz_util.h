// What the fuzz harnesses share: a scratch folder per process for the files they write, on a RAM
// file system where there is one (on ext4, rewriting a file and closing it flushes it to disk
// (auto_da_alloc), which cost a tenth of each run), removed at exit.
#pragma once
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace tpde::fuzz {

// The folder, named after the harness (`tag`) and the process.
inline const std::string& scratch_dir(const char* tag) {
  static const std::string d = [tag] {
    std::error_code ec;
    const std::filesystem::path root =
        std::filesystem::is_directory("/dev/shm", ec) ? "/dev/shm" : std::filesystem::temp_directory_path();
    auto p = root / (std::string("tpde-fuzz-") + tag + "-" + std::to_string(getpid()));
    std::filesystem::create_directories(p);
    return p.string();
  }();
  // Registered after d is built, so it runs before d is destroyed (exit handlers run in reverse).
  static const bool cleanup = std::atexit([] {
                                std::error_code ignored;
                                std::filesystem::remove_all(d, ignored);
                              }) == 0;
  (void)cleanup;
  return d;
}

}  // namespace tpde::fuzz
