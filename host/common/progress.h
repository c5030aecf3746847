// Progress of a long phase on stderr: a live line with percentage, rate and time left when
// stderr is a terminal, otherwise a plain line at each quarter once the phase has run a second.
// It also reports to the caller's Monitor (tpde/monitor.h) about every percent, and throws
// Cancelled from add() once the monitor asks to stop. Thread-safe; silent if neither is wanted.
#pragma once
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

#include <tpde/monitor.h>

namespace tpde {

// Where a phase's progress goes: stderr lines (print), the caller's monitor, both or neither.
struct ProgressSink {
  bool print = false;
  const Monitor* monitor = nullptr;
};

class Progress {
 public:
  Progress(std::string phase, uint64_t total, ProgressSink sink, std::string unit = "");
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  void add(uint64_t n);  // n more units done

 private:
  void print(uint64_t done, bool final);
  std::string phase_, unit_;
  uint64_t total_;
  bool enabled_, tty_;
  const Monitor* monitor_;
  std::atomic<uint64_t> done_{0};
  std::atomic<int> quarter_{0};
  std::chrono::steady_clock::time_point start_, last_;
  std::mutex mutex_;
};

}  // namespace tpde
