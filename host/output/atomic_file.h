// Outputs appear complete, all together, or not at all. An OutputBatch writes each output to a
// temporary beside its target and renames them all into place only when every one is complete:
// a failure or an interrupt before that leaves every earlier result as it was. A target that is a
// device or a pipe (/dev/null, /dev/stdout) cannot be renamed onto: it is written through, at the
// commit, before any rename. SIGINT, SIGTERM and SIGHUP remove pending temporaries; one arriving
// during the renames waits until they are done.
#pragma once
#include <functional>
#include <ostream>
#include <string>
#include <vector>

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

}  // namespace tpde
