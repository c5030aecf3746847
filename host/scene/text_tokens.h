// Lines, tokens and numbers of OBJ and MTL text: the OBJ parser's and the MTL pre-scan's. Tokens
// are split at spaces and tabs only, as tinyobjloader's LoadMtl splits them, so that the MTL
// pre-scan and LoadMtl agree on which line is a `Kd`. The text has uniform LF line endings
// (text_file.h).
#pragma once
#include <charconv>
#include <string>
#include <string_view>
#include <vector>

namespace tpde {

inline bool is_token_space(char c) { return c == ' ' || c == '\t'; }

// The whitespace-separated tokens of one line.
inline void split_tokens(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_token_space(line[i])) ++i;
    const size_t b = i;
    while (i < line.size() && !is_token_space(line[i])) ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
}

// Calls f(line_number, line) for every line of an LF-separated text.
template <class F>
void for_each_line(const std::string& text, F&& f) {
  long lineno = 0;
  size_t at = 0;
  while (at < text.size()) {
    size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    f(++lineno, std::string_view(text).substr(at, end - at));
    at = end + 1;
  }
}

// A whole token as a double (from_chars: no locale, no hex, "nan" and "inf" parse as such).
inline bool parse_double(std::string_view s, double* out) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

inline bool parse_long(std::string_view s, long* out) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

}  // namespace tpde
