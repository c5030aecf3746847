// Watching and stopping a solve or a render from the caller: progress of each phase as it runs,
// and a request to stop that the work honours at its next check (a GUI's stop button, Python's
// Ctrl-C). Options::monitor and RenderOptions::monitor point to one; none by default.
#pragma once
#include <atomic>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

namespace tpde {

// Thrown by a solve or a render whose monitor asked it to stop; nothing it would have returned
// exists, and no file was written.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

struct Monitor {
  // Set from any thread; the work throws Cancelled at its next check (within a fraction of a
  // phase: every progress step and between stages).
  std::atomic<bool> cancel{false};
  // Set from any thread or a signal handler: a solve in rounds (Options::target_error,
  // time_limit) ends them after the round under way, as its stop rule would (Stats::stopped_by
  // "interrupt"), and goes on to the refinement and the result; ignored outside rounds.
  std::atomic<bool> stop_rounds{false};
  // Written by the solve: the rounds completed while more may follow, 0 before the first ends and
  // once they have ended (a signal handler reads it to tell whether stop_rounds would leave a
  // result; the solve writes it through a const Monitor, hence mutable).
  mutable std::atomic<uint64_t> rounds_done{0};
  // Called from the worker threads, possibly several at once, at about every percent of a phase
  // and at its end: the phase ("tracing", "estimating 2/3", "shadow rays", ...), units done, and
  // the phase's total. Must be thread-safe and quick; may be empty.
  std::function<void(const std::string& phase, uint64_t done, uint64_t total)> progress;

  void check() const {
    if (cancel.load(std::memory_order_relaxed)) throw Cancelled();
  }
};

// Throws Cancelled when `m` is set and asks to stop.
inline void check_cancel(const Monitor* m) {
  if (m) m->check();
}

}  // namespace tpde
