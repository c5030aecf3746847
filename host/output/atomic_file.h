// Outputs appear complete, all together, or not at all. An OutputBatch writes each output to a
// temporary beside its target and renames them all into place only when every one is complete:
// a failure or an interrupt before that leaves every earlier result as it was. A target that is a
// device or a pipe (/dev/null, /dev/stdout) cannot be renamed onto: it is written through, at the
// commit, before any rename. SIGINT, SIGTERM and SIGHUP remove pending temporaries; one arriving
// during the renames waits until they are done. The one exception: the first SIGINT while a solve's
// rounds are under way (interrupt_stops_rounds) ends the rounds instead, so that the result of
// those completed is written.
#pragma once
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include <tpde/monitor.h>

namespace tpde {

class OutputBatch {
 public:
  OutputBatch() = default;
  OutputBatch(const OutputBatch&) = delete;
  OutputBatch& operator=(const OutputBatch&) = delete;
  ~OutputBatch();  // an uncommitted batch removes its temporaries

  // Writes `path` through `fill` into its temporary now (or, for a device or a pipe, keeps `fill`
  // for the commit). Throws std::runtime_error naming the path on any I/O failure.
  void add(const std::string& path, std::function<void(std::ostream&)> fill);
  // Writes the devices and pipes, then renames every temporary into place.
  void commit();

 private:
  struct Pending {
    std::string path, tmp;  // tmp empty: written through at the commit
    std::function<void(std::ostream&)> fill;
    int slot = -1;  // in the signal handler's table
  };
  std::vector<Pending> pending_;
};

// One output on its own: an OutputBatch of one.
void write_atomically(const std::string& path, const std::function<void(std::ostream&)>& fill);

// Installs the handler that removes pending temporaries on SIGINT, SIGTERM and SIGHUP, and ignores
// SIGPIPE (a closed pipe then fails the write instead of killing the process). Idempotent.
void install_interrupt_cleanup();

// While `m` is set, a first SIGINT that arrives once m's solve has completed a round and may run
// more sets m->stop_rounds and returns (it says so on stderr); a second SIGINT, or one before the
// first round is complete or after the rounds, ends the process as before. `m` must stay alive
// until this is called again with nullptr.
void interrupt_stops_rounds(Monitor* m);

}  // namespace tpde
