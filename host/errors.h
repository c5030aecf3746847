// The error types the pipeline throws: InputError for a bad scene or option value (exit 1),
// naming the file and line where there is one.
#pragma once
#include <stdexcept>
#include <string>

namespace tpde {

class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, long line, const std::string& what)
      : std::runtime_error(format(file, line, what)), file_(file), line_(line) {}
  const std::string& file() const { return file_; }
  long line() const { return line_; }

 private:
  static std::string format(const std::string& file, long line, const std::string& what) {
    if (file.empty()) return what;
    std::string s;
    s.reserve(file.size() + what.size() + 24);
    s.append(file);
    if (line > 0) s.append(1, ':').append(std::to_string(line));
    s.append(": ").append(what);
    return s;
  }
  std::string file_;
  long line_;
};

}  // namespace tpde
