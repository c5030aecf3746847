// Reading a scene's text inputs (OBJ, MTL) exactly once, whatever they are: regular files, named
// pipes or process substitutions. Sizes and line lengths are capped, so that an input that never
// ends (an MTL named /dev/zero) is an error instead of unbounded memory. Line endings are made
// uniform (CRLF and lone CR become LF), so every later stage counts the same lines; a NUL byte is
// refused (tinyobjloader's MTL reader would end the line there, the MTL pre-scan would not).
#pragma once
#include <cstdint>
#include <string>

namespace tpde {

struct TextLimits {
  uint64_t max_bytes = uint64_t(2) << 30;  // 2 GiB
  uint64_t max_line = uint64_t(1) << 20;   // 1 MiB: no sensible OBJ or MTL line comes near it
};

// The whole text of `path`, or InputError (no such file, a directory, unreadable, too large, a
// line too long, a NUL byte).
std::string read_text_file(const std::string& path, const TextLimits& limits = {});

}  // namespace tpde
