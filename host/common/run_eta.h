// Where a progress line stands in the whole run: the solve says which steps are to come (its
// passes, then the refinement's rounds) and reports each as it ends. During the passes a line adds
// the time left in all of them (at the mean pass so far) and whether the refinement follows;
// during the refinement, its round and the vertices added so far, since how many rounds it takes
// shows only as they run.
#pragma once
#include <cstdint>
#include <mutex>
#include <string>

namespace tpde {

class RunEta {
 public:
  // A solve's passes begin: `passes` of them in this round, then the refinement if `refines`.
  void begin(uint64_t passes, bool refines);
  void pass_done(double seconds);
  void refinement_begins();
  void round_done(uint64_t added);  // a refinement round ended, having added this many vertices
  void end();                       // the steps are over: progress lines show their own phase alone
  // What a progress line adds to its own phase's time left, e.g. " · 12 s to the refinement",
  // given that phase's own seconds left; empty outside a solve's steps.
  std::string after(double phase_left) const;

 private:
  mutable std::mutex mutex_;
  bool active_ = false, refines_ = false, refining_ = false;
  uint64_t passes_ = 0, passes_done_ = 0, rounds_done_ = 0;
  double pass_seconds_ = 0, step_start_ = 0;  // step_start_: when the current pass began
  uint64_t added_total_ = 0;
};

RunEta& run_eta();  // the process's one (progress goes to its one stderr)

}  // namespace tpde
