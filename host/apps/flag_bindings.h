// The readers a flag entry binds to its field (numbers in their range, choices, switches, text),
// each given the field as an accessor `get(target) -> T&`, so one entry names its field once.
#pragma once
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "apps/option_table.h"
#include "apps/value_parsers.h"

namespace tpde::cli {

// A value as --help shows a default: counts in full, reals as the range messages write them.
template <class T>
std::string shown(const T& v) {
  if constexpr (std::is_floating_point_v<T>)
    return bound_text(double(v), false);
  else
    return std::to_string(v);
}

template <class Target>
[[noreturn]] void refuse(const Flag<Target>& f, const std::string& text) {
  throw UsageError{f.flag() + ": " + f.range_or_null()->words(false) + ", got '" + text + "'"};
}

template <class Target, class Get>
using FieldOf = std::remove_reference_t<decltype(std::declval<Get>()(std::declval<Target&>()))>;

// A number within the flag's range (0 too is refused where 0 means the default: the default is
// the flag left out). Bytes take a unit (--memory 1.5G).
template <class Target, class Get>
Binding<Target> number(Get get, bool bytes = false) {
  using T = FieldOf<Target, Get>;
  return {.set =
              [get, bytes](Target& t, const std::string& text, const Flag<Target>& f) {
                const Range& r = *f.range_or_null();
                T v{};
                if constexpr (std::is_same_v<T, uint64_t>)
                  v = bytes ? byte_count(f.flag(), text, r.words(false))
                            : cli::number<T>(f.flag(), text, r.words(false));
                else
                  v = cli::number<T>(f.flag(), text, r.words(false));
                if (!(double(v) >= r.lo && double(v) <= r.hi)) refuse(f, text);
                get(t) = v;
              },
          .show = [get](const Target& t) { return shown(get(const_cast<Target&>(t))); }};
}

// One of `values` (CLI11 refuses any other), stored as its value.
template <class Target, class Get>
Binding<Target> choice(Get get, std::vector<std::pair<std::string, FieldOf<Target, Get>>> values) {
  std::vector<std::string> names;
  for (const auto& v : values) names.push_back(v.first);
  return {.set =
              [get, values](Target& t, const std::string& text, const Flag<Target>&) {
                for (const auto& [name, value] : values)
                  if (name == text) get(t) = value;
              },
          .show =
              [get, values](const Target& t) {
                for (const auto& [name, value] : values)
                  if (value == get(const_cast<Target&>(t))) return name;
                return std::string();
              },
          .choices = names};
}

// A switch that stores `value` when given.
template <class Target, class Get>
Binding<Target> sets(Get get, bool value) {
  return {.set = [get, value](Target& t, const std::string&, const Flag<Target>&) { get(t) = value; },
          .show = [](const Target&) { return std::string(); },
          .is_switch = true};
}

// The text as given (a file name).
template <class Target, class Get>
Binding<Target> text(Get get) {
  return {.set = [get](Target& t, const std::string& s, const Flag<Target>&) { get(t) = s; },
          .show = [](const Target&) { return std::string(); }};
}

// Any other reader: `set(target, text, flag)`, no default shown unless `show` gives one.
template <class Target, class Set>
Binding<Target> custom(Set set, std::function<std::string(const Target&)> show = {}) {
  return {.set = set, .show = show ? show : [](const Target&) { return std::string(); }};
}

// The binding taking the flag again and again, each value in turn (--emit).
template <class Target>
Binding<Target> repeated(Binding<Target> b) {
  b.repeats = true;
  return b;
}

}  // namespace tpde::cli
