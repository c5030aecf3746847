// The typed readers of tpde-cl's flag values: counts (with k, M, G, T), byte counts, triples,
// directions. Each reads the whole text once and throws UsageError, naming the flag, otherwise.
#pragma once
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <type_traits>

namespace tpde::cli {

// A usage error: the flag, what went wrong; parse() turns it into exit status 2.
struct UsageError {
  std::string what;
};

// The value of a numeric flag, read whole (from_chars: no trailing text, no wrap-around, no
// locale); on failure the message says the flag's accepted range in words.
template <class T>
T number(const std::string& flag, const std::string& text, const std::string& range) {
  T v{};
  const char* b = text.data();
  const char* e = b + text.size();
  if (std::is_unsigned_v<T> && b < e && *b == '-') b = e;  // from_chars would refuse it too; be explicit
  const auto r = std::from_chars(b, e, v);
  if constexpr (std::is_integral_v<T>) {
    // A count with a decimal suffix, k or K, M, G, T (--photons 4M, 2.5k, --threads 1k): a whole
    // number that the type holds, after a product within 1e-9 of one is taken as it (0.3k is 300).
    static const std::map<char, double> scale = {{'k', 1e3}, {'K', 1e3}, {'M', 1e6}, {'G', 1e9}, {'T', 1e12}};
    const auto unit = b < e ? scale.find(e[-1]) : scale.end();
    if (unit != scale.end()) {
      double d = 0;
      const auto rd = std::from_chars(b, e - 1, d);
      const double raw = d * unit->second, whole = std::nearbyint(raw);
      const double top = std::is_unsigned_v<T> ? 18446744073709551616.0 : double(std::numeric_limits<T>::max()) + 1.0;
      if (rd.ec == std::errc() && rd.ptr == e - 1 && std::fabs(raw - whole) <= 1e-9 * std::max(1.0, whole) &&
          whole >= 0 && whole < std::min(top, double(std::numeric_limits<T>::max()) + 1.0))
        return T(whole);
      throw UsageError{flag + ": " + range + ", got '" + text + "'"};
    }
  }
  if constexpr (std::is_integral_v<T>) {
    // A count in scientific notation (--photons 1e6, 2.5e5) is fine when it is a whole number
    // that the type holds.
    if (b != e && r.ptr != e && text.find_first_of("eE") != std::string::npos) {
      double d = 0;
      const auto rd = std::from_chars(b, e, d);
      const double top = std::is_unsigned_v<T> ? 18446744073709551616.0 : double(std::numeric_limits<T>::max()) + 1.0;
      if (rd.ec == std::errc() && rd.ptr == e && d >= double(std::numeric_limits<T>::min()) && d < top &&
          d == std::floor(d))
        return T(d);
    }
  }
  if (b == e || r.ec != std::errc() || r.ptr != e) throw UsageError{flag + ": " + range + ", got '" + text + "'"};
  return v;
}

// A byte count: a whole number of bytes, or a number with a unit, case as written: K, M, G, T (or
// KiB .. TiB) are powers of 1024, kB, MB, GB, TB powers of 1000 (--memory 1.5G, 800MB).
uint64_t byte_count(const std::string& flag, const std::string& text, const std::string& range);

// "A" or "A,B,C": one value for all three, or three; false when malformed or not finite (as
// floats: beyond a float's range too).
bool parse_triple(const std::string& text, std::array<double, 3>& out);
bool parse_triple(const std::string& text, std::array<float, 3>& out);
// "X,Y,Z": three values, finite as floats.
bool parse_direction(const std::string& text, std::array<float, 3>& out);

}  // namespace tpde::cli
