// Progress of a long phase on stderr: a live line with percentage, rate and time left when
// stderr is a terminal, otherwise a plain line at each quarter once the phase has run a second.
// Thread-safe; silent if disabled.
#pragma once
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace tpde {

class Progress {
 public:
  Progress(std::string phase, uint64_t total, bool enabled, std::string unit = "");
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  void add(uint64_t n);  // n more units done

 private:
  void print(uint64_t done, bool final);
  std::string phase_, unit_;
  uint64_t total_;
  bool enabled_, tty_;
  std::atomic<uint64_t> done_{0};
  std::atomic<int> quarter_{0};
  std::chrono::steady_clock::time_point start_, last_;
  std::mutex mutex_;
};

}  // namespace tpde
