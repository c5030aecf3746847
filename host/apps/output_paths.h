// The outputs a command names, checked before any work: each in an existing folder, none a folder
// itself, none naming the same file as another output or as an input the scene was read from (the
// OBJ, its MTLs). Files are compared by device and inode, so links, hard links and relative
// paths are caught; outputs that do not exist yet are compared by their absolute, normalised path.
// Character devices (/dev/null) may take several outputs.
#pragma once
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace tpde::cli {

// What is wrong with an output, for a usage error ("--stats: names the same file as --output").
struct OutputPathError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// outputs: (flag, path) pairs; empty paths are skipped. Throws OutputPathError.
void check_output_paths(const std::vector<std::pair<std::string, std::string>>& outputs,
                        const std::vector<std::string>& inputs);

}  // namespace tpde::cli
