// Capped, single-pass reading of text inputs with line endings made uniform.
#include "scene/text_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <tpde/load.h>

namespace tpde {

std::string read_text_file(const std::string& path, const TextLimits& limits) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw InputError(path, 0, "no such file");
  if (fs::is_directory(st)) throw InputError(path, 0, "is a directory, not a scene file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, std::string("cannot be read (") + std::strerror(errno) + ")");
  std::string out;
  if (fs::is_regular_file(st)) {
    const auto size = fs::file_size(path, ec);
    if (!ec && size > limits.max_bytes)
      throw InputError(path, 0,
                       "is " + std::to_string(size) + " bytes, more than the " + std::to_string(limits.max_bytes) +
                           " a scene file may have");
    if (!ec) out.reserve(size_t(size));
  }
  char buf[1 << 16];
  uint64_t line_len = 0, line = 1;
  bool after_cr = false;
  while (in) {
    in.read(buf, sizeof buf);
    const std::streamsize n = in.gcount();
    for (std::streamsize i = 0; i < n; ++i) {
      const char c = buf[i];
      if (c == '\n' && after_cr) {  // the LF of a CRLF: the line already ended at the CR
        after_cr = false;
        continue;
      }
      after_cr = c == '\r';
      if (c == '\n' || c == '\r') {
        out.push_back('\n');
        line_len = 0;
        ++line;
        continue;
      }
      // A NUL ends a line for tinyobjloader's MTL reader (C strings) but not for ours: refuse it.
      if (c == '\0') throw InputError(path, long(line), "contains a NUL byte: not a text scene file");
      out.push_back(c);
      if (++line_len > limits.max_line)
        throw InputError(path, long(line),
                         "line longer than " + std::to_string(limits.max_line) + " characters: not a text scene file");
    }
    if (out.size() > limits.max_bytes)
      throw InputError(
          path, 0,
          "more than the " + std::to_string(limits.max_bytes) + " bytes a scene file may have (an endless input?)");
  }
  if (in.bad()) throw InputError(path, 0, std::string("read failed (") + std::strerror(errno) + ")");
  return out;
}

}  // namespace tpde
