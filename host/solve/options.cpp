// The device grammar, parsed once into a DeviceSpec, and each setting's range in words
// (solve/option_ranges.h holds the ranges and validate()).
#include <charconv>

#include <tpde/options.h>

#include "solve/option_ranges.h"

namespace tpde {

namespace {

// A whole number from 0 to INT_MAX, the whole token (from_chars: no sign, no spaces, no overflow).
bool parse_index(const std::string& s, size_t b, size_t e, int* out) {
  if (b >= e || s[b] == '-' || s[b] == '+') return false;
  const auto r = std::from_chars(s.data() + b, s.data() + e, *out);
  return r.ec == std::errc() && r.ptr == s.data() + e;
}

}  // namespace

DeviceSpec DeviceSpec::parse(const std::string& text) {
  DeviceSpec d;
  if (text == "auto") return d;
  if (text == "cpu") return d.kind = Kind::Cpu, d;
  if (text == "pocl") return d.kind = Kind::Pocl, d;
  d.kind = Kind::OpenCL;
  if (text == "opencl") return d.platform = d.device = -1, d;
  const size_t colon = text.find(':', 7);
  if (text.rfind("opencl:", 0) == 0 && colon != std::string::npos && parse_index(text, 7, colon, &d.platform) &&
      parse_index(text, colon + 1, text.size(), &d.device))
    return d;
  throw OptionError("device", option_range("device") + ", got '" + text + "'");
}

std::string DeviceSpec::str() const {
  switch (kind) {
    case Kind::Auto:
      return "auto";
    case Kind::Cpu:
      return "cpu";
    case Kind::Pocl:
      return "pocl";
    case Kind::OpenCL:
      return platform < 0 ? "opencl" : "opencl:" + std::to_string(platform) + ":" + std::to_string(device);
  }
  return "?";
}

std::string option_range(const std::string& setting) {
  if (setting == "device") return "must be auto, cpu, pocl, opencl or opencl:P:D (P and D whole numbers from 0)";
  const Range* r = range_of(setting);
  return r ? r->words() : std::string();
}

}  // namespace tpde
