// Outputs appear complete or not at all: they are written to a temporary file beside the target
// and renamed into place only when fully written. Temporaries still open when SIGINT or SIGTERM
// arrives are removed before the process exits non-zero.
#pragma once
#include <functional>
#include <ostream>
#include <string>

namespace tpde {

// Writes path through `fill`; throws std::runtime_error (naming the path) on any I/O failure,
// leaving whatever was at path untouched.
void write_atomically(const std::string& path, const std::function<void(std::ostream&)>& fill);

// Installs the SIGINT/SIGTERM handler that removes pending temporaries (idempotent).
void install_interrupt_cleanup();

}  // namespace tpde
