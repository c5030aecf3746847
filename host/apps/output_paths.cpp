// Output path checks (output_paths.h).
#include "apps/output_paths.h"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>

namespace tpde::cli {
namespace {

namespace fs = std::filesystem;

// What a path names: an existing file by device and inode, a file to be created by its path.
struct Identity {
  bool exists = false, chardev = false;
  dev_t dev = 0;
  ino_t ino = 0;
  std::string path;  // absolute, normalised (for files that do not exist yet)
  bool operator==(const Identity& o) const {
    return exists == o.exists && (exists ? dev == o.dev && ino == o.ino : path == o.path);
  }
};

Identity identity(const std::string& p) {
  Identity id;
  struct stat st;
  if (stat(p.c_str(), &st) == 0) {
    id.exists = true;
    id.chardev = S_ISCHR(st.st_mode);
    id.dev = st.st_dev;
    id.ino = st.st_ino;
  } else {
    std::error_code ec;
    id.path = fs::weakly_canonical(fs::absolute(p, ec), ec).string();
  }
  return id;
}

}  // namespace

void check_output_paths(const std::vector<std::pair<std::string, std::string>>& outputs,
                        const std::vector<std::string>& inputs) {
  std::vector<std::pair<std::string, Identity>> seen;
  for (const auto& [flag, path] : outputs) {
    if (path.empty()) continue;
    const Identity id = identity(path);
    std::error_code ec;
    if (id.exists && fs::is_directory(path, ec)) throw OutputPathError(flag + ": " + path + " is a folder");
    const fs::path dir = fs::absolute(path, ec).parent_path();
    if (!fs::is_directory(dir, ec)) throw OutputPathError(flag + ": the folder " + dir.string() + " does not exist");
    for (const std::string& in : inputs)
      if (identity(in) == id && !id.chardev)
        throw OutputPathError(flag + ": " + path + " is the input " + in + "; it would be overwritten");
    for (const auto& [other, oid] : seen)
      if (oid == id && !id.chardev)
        throw OutputPathError(flag + ": names the same file as " + other + " (" + path + ")");
    seen.emplace_back(flag, id);
  }
}

}  // namespace tpde::cli
