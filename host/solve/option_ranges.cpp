// The ranges of Options' numeric settings, in one table that validate() walks.
#include "solve/option_ranges.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <utility>

#include <tpde/options.h>

namespace tpde {

namespace {

// Lengths are used as floats, and squared (r^2, areas): 1e-18 .. 1e18 keeps both normal floats.
constexpr Range kLength{.what = "a length", .lo = 1e-18, .hi = 1e18, .unit = "scene units", .whole = false};

constexpr Range kImageSide{.hi = 16384, .unit = "pixels"};

struct Setting {
  const char* name;
  Range range;
  std::function<double(const Options&)> value;
};

template <class T>
std::function<double(const Options&)> field(T Options::*member) {
  return [member](const Options& o) { return double(o.*member); };
}

Range with_zero(Range r, const char* zero) { return r.zero = zero, r; }

const std::vector<Setting>& settings() {
  static const std::vector<Setting> table = {
      {"photons", {}, field(&Options::photons)},
      {"radius", with_zero(kLength, "the radius rule's"), field(&Options::radius)},
      {"seed", {.lo = 0}, field(&Options::seed)},
      {"passes", {.top = "the number of photons"}, field(&Options::passes)},
      {"replicates", {.hi = 4096}, field(&Options::replicates)},
      {"target_error",
       {.what = "a relative standard error", .lo = 1e-6, .hi = 1, .zero = "off", .whole = false},
       field(&Options::target_error)},
      {"time_limit",
       {.what = "a number of seconds", .lo = 1e-3, .hi = 1e9, .zero = "off", .whole = false},
       field(&Options::time_limit)},
      {"max_edge", with_zero(kLength, "no limit"), field(&Options::max_edge)},
      {"max_vertices",
       {.hi = 4294967295.0, .zero = "500,000, or what the memory holds"},
       field(&Options::max_vertices)},
      {"crease_degrees",
       {.what = "an angle", .lo = 0, .hi = 180, .unit = "degrees", .whole = false},
       field(&Options::crease_degrees)},
      {"max_bounces", {}, field(&Options::max_bounces)},
      {"direct_samples", {.hi = 1 << 20}, field(&Options::direct_samples)},
      {"patches_per_face", {.hi = 64, .zero = "chosen from radius and ray count"}, field(&Options::patches_per_face)},
      {"slabs", {.hi = 64, .zero = "chosen"}, field(&Options::slabs)},
      {"tile_size", {.hi = 4096, .zero = "the back end's"}, field(&Options::tile_size)},
      {"memory",
       {.what = "a number of bytes",
        .lo = 0,
        .more = ", or a number with a unit (case as written: K, M, G, T: 1024-based; kB, MB, GB, TB: 1000-based)"},
       field(&Options::memory)},
      {"image_pixels",
       {.what = "a number of pixels", .lo = 0, .hi = kImageSide.hi * kImageSide.hi},
       field(&Options::image_pixels)},
      {"sun_diameter",
       {.what = "a number", .lo = 0, .hi = 90, .unit = "degrees", .whole = false},
       [](const Options& o) { return o.sun ? double(o.sun->diameter_degrees) : 0.0; }},
  };
  return table;
}

}  // namespace

const Range& image_side() { return kImageSide; }

std::string bound_text(double v, bool whole) {
  if (whole) return v >= 0x1p64 ? std::to_string(UINT64_MAX) : std::to_string(uint64_t(v));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  std::string s = buf;
  if (const size_t e = s.find('e'); e != std::string::npos) {
    std::string exp = s.substr(e + 1);
    const bool negative = exp[0] == '-';
    exp = exp.substr(exp.find_first_not_of("+-0"));
    s = s.substr(0, e + 1) + (negative ? "-" : "") + exp;
  }
  return s;
}

std::string Range::span(bool with_zero) const {
  const std::string from = std::string(what) + " from " + bound_text(lo, whole) + " to " +
                           (top ? std::string(top) : bound_text(hi, whole)) + (*unit ? " " : "") + unit;
  return (with_zero && zero ? "0 (" + std::string(zero) + ") or " : std::string()) + from + more;
}

const Range* range_of(const std::string& setting) {
  for (const Setting& s : settings())
    if (setting == s.name) return &s.range;
  return nullptr;
}

void validate(const Options& o) {
  for (const Setting& s : settings())
    if (!s.range.holds(s.value(o))) throw OptionError(s.name, s.range.words());
  if (o.passes > o.photons) throw OptionError("passes", range_of("passes")->words());
  auto finite_nonneg = [](const std::array<float, 3>& c) {
    return c[0] >= 0.f && c[1] >= 0.f && c[2] >= 0.f && std::isfinite(c[0] + c[1] + c[2]);
  };
  auto direction = [](const std::array<float, 3>& d) {
    return std::isfinite(d[0] + d[1] + d[2]) && d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > 0.f;
  };
  if (!finite_nonneg(o.sky)) throw OptionError("sky", "the sky radiance must be finite and >= 0 in every channel");
  if (!direction(o.up)) throw OptionError("up", "must be a finite, non-zero direction");
  if (o.sun) {
    if (!direction(o.sun->direction))
      throw OptionError("sun", "the direction toward the sun must be finite and non-zero");
    if (!finite_nonneg(o.sun->irradiance))
      throw OptionError("sun", "the sun's irradiance must be finite and >= 0 in every channel");
  }
}

}  // namespace tpde
