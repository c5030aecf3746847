// InputError's message: "file:line: what", or "file: what" when the line is unknown.
#include <tpde/load.h>

namespace tpde {
namespace {

std::string format(const std::string& file, long line, const std::string& what) {
  if (file.empty()) return what;
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line);
  return s + ": " + what;
}

}  // namespace

InputError::InputError(const std::string& file, long line, const std::string& what)
    : std::runtime_error(format(file, line, what)), file_(file), line_(line) {}

}  // namespace tpde
