// The typed readers of flag values that are not templates: byte counts and triples.
#include "apps/value_parsers.h"

#include <cctype>
#include <cstdio>

namespace tpde::cli {

// A byte count: a whole number of bytes, or a number with a unit, case as written: K, M, G, T (or
// KiB .. TiB) are powers of 1024, kB, MB, GB, TB powers of 1000 (--memory 1.5G, 800MB). The bytes
// are rounded down, after a product within 1e-9 of a whole number is taken as that number (8.2GB
// is 8,200,000,000 bytes, not the 8,199,999,999 that the double product would floor to). Refused:
// a fraction of a byte (1.5B), a count that rounds to no bytes (0.5B would read as "no budget"),
// one that 64 bits cannot hold.
uint64_t byte_count(const std::string& flag, const std::string& text, const std::string& range) {
  static const std::map<std::string, double> units = {
      {"B", 1.0},    {"K", 0x1p10},   {"KiB", 0x1p10}, {"M", 0x1p20}, {"MiB", 0x1p20}, {"G", 0x1p30}, {"GiB", 0x1p30},
      {"T", 0x1p40}, {"TiB", 0x1p40}, {"kB", 1e3},     {"MB", 1e6},   {"GB", 1e9},     {"TB", 1e12}};
  size_t cut = text.size();
  while (cut > 0 && std::isalpha(static_cast<unsigned char>(text[cut - 1]))) --cut;
  const auto unit = units.find(text.substr(cut));
  if (cut == text.size() || cut == 0 || unit == units.end()) return number<uint64_t>(flag, text, range);
  double x = 0;
  const char *b = text.data(), *e = b + cut;
  const auto r = std::from_chars(b, e, x);
  const double raw = x * unit->second, whole = std::nearbyint(raw);
  const double bytes = std::fabs(raw - whole) <= 1e-9 * std::max(1.0, whole) ? whole : std::floor(raw);
  const bool fraction_of_a_byte = unit->second == 1.0 && x != std::floor(x);
  if (r.ec != std::errc() || r.ptr != e || *b == '-' || !(bytes >= 0.0 && bytes < 18446744073709551616.0) ||
      (x > 0 && bytes < 1.0) || fraction_of_a_byte)
    throw UsageError{flag + ": " + range + ", got '" + text + "'"};
  return uint64_t(bytes);
}

// "A" or "A,B,C": one value for all three, or three; false when malformed or not finite.
bool parse_triple(const std::string& text, std::array<double, 3>& out) {
  double v[3];
  char tail = 0;
  const int n = std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &tail);
  if (n == 3 && text.find_first_of(" \t") == std::string::npos) {
    out = {v[0], v[1], v[2]};
  } else if (std::sscanf(text.c_str(), "%lf%c", &v[0], &tail) == 1 && text.find_first_of(" \t,") == std::string::npos) {
    out = {v[0], v[0], v[0]};
  } else {
    return false;
  }
  return std::isfinite(out[0] + out[1] + out[2]);
}

// As above, in floats: false too where a value is beyond a float's range.
bool parse_triple(const std::string& text, std::array<float, 3>& out) {
  std::array<double, 3> d;
  if (!parse_triple(text, d)) return false;
  out = {float(d[0]), float(d[1]), float(d[2])};
  return std::isfinite(out[0] + out[1] + out[2]);
}

bool parse_direction(const std::string& text, std::array<float, 3>& out) {
  return std::count(text.begin(), text.end(), ',') == 2 && parse_triple(text, out);
}

}  // namespace tpde::cli
