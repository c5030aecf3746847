// The whole run's time left (run_eta.h).
#include "common/run_eta.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace tpde {
namespace {

using Clock = std::chrono::steady_clock;
double now_seconds() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

std::string seconds_text(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0f s", std::max(0.0, s));
  return b;
}

}  // namespace

void RunEta::begin(uint64_t passes, bool refines) {
  std::lock_guard<std::mutex> lock(mutex_);
  active_ = true, refines_ = refines, refining_ = false;
  passes_ = passes, passes_done_ = 0, rounds_done_ = 0;
  pass_seconds_ = 0, added_total_ = 0;
  step_start_ = now_seconds();
}

void RunEta::pass_done(double seconds) {
  std::lock_guard<std::mutex> lock(mutex_);
  pass_seconds_ += seconds, ++passes_done_;
  step_start_ = now_seconds();
}

void RunEta::refinement_begins() {
  std::lock_guard<std::mutex> lock(mutex_);
  refining_ = true;
}

void RunEta::round_done(uint64_t added) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++rounds_done_, added_total_ += added;
}

void RunEta::end() {
  std::lock_guard<std::mutex> lock(mutex_);
  active_ = false;
}

std::string RunEta::after(double phase_left) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!active_) return "";
  const double in_step = now_seconds() - step_start_;
  if (!refining_) {
    if (passes_ == 0 || passes_done_ == 0) return "";  // rounds of unknown count, or no pass timed yet
    const double mean = pass_seconds_ / double(passes_done_);
    const double left =
        std::max(phase_left, mean - in_step) + mean * double(passes_ - std::min(passes_, passes_done_ + 1));
    return refines_ ? " · " + seconds_text(left) + " to the refinement"
                    : " · run: about " + seconds_text(left) + " left";
  }
  // The refinement's rounds end where one adds under a thousandth of the mesh, which no earlier
  // round foretells (their additions rise, then fall, by the scene): the line says how far it is
  // (its phases name the round).
  return rounds_done_ ? " · " + std::to_string(added_total_) + " vertices added so far" : "";
}

RunEta& run_eta() {
  static RunEta eta;
  return eta;
}

}  // namespace tpde
