// Option checks in the library's own terms (OptionError names the setting and says the range in
// words) and the device grammar, parsed once into a DeviceSpec.
#include <charconv>
#include <cmath>
#include <map>

#include <tpde/options.h>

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
  static const std::map<std::string, std::string> words = {
      {"device", "must be auto, cpu, pocl, opencl or opencl:P:D (P and D whole numbers from 0)"},
      {"photons", "must be a whole number from 1 to 18446744073709551615"},
      {"radius", "must be 0 (the default, from the scene's size) or a length from 1e-18 to 1e18 scene units"},
      {"seed", "must be a whole number from 0 to 18446744073709551615"},
      {"passes", "must be a whole number from 1 to the number of photons"},
      {"replicates", "must be a whole number from 1 (one scramble) to 4096"},
      {"target_error", "must be 0 (off) or a relative standard error from 1e-6 to 1"},
      {"time_limit", "must be 0 (off) or a number of seconds from 0.001 to 1e9"},
      {"max_edge", "must be 0 (no refinement) or a length from 1e-18 to 1e18 scene units"},
      {"max_vertices", "must be a whole number from 1 to 4294967295 (0: the default)"},
      {"crease_degrees", "must be an angle from 0 to 180 degrees"},
      {"max_bounces", "must be a whole number from 1 to 18446744073709551615"},
      {"direct_samples", "must be a whole number from 1 to 1048576"},
      {"patches_per_face", "must be a whole number from 1 to 64 (0: chosen)"},
      {"slabs", "must be a whole number from 1 to 64 (0: chosen)"},
      {"tile_size", "must be a whole number from 1 to 4096 (0: chosen)"},
      {"memory",
       "must be a number of bytes from 0 (no budget) to 18446744073709551615, or a number with a unit "
       "(case as written: K, M, G, T: 1024-based; kB, MB, GB, TB: 1000-based)"},
      {"image_pixels", "must be a number of pixels from 0 (no image) to 268435456 (16384 x 16384)"}};
  const auto it = words.find(setting);
  return it == words.end() ? std::string() : it->second;
}

void validate(const Options& o) {
  // Lengths are used as floats, and squared (r^2, areas): 1e-18 .. 1e18 keeps both normal floats.
  auto length_ok = [](double x) { return x == 0 || (x >= 1e-18 && x <= 1e18); };
  auto fail = [](const char* setting) { throw OptionError(setting, option_range(setting)); };
  if (o.photons == 0) fail("photons");
  if (!length_ok(o.radius)) fail("radius");
  if (o.passes < 1 || o.passes > o.photons) fail("passes");
  if (o.replicates < 1 || o.replicates > 4096) fail("replicates");
  if (!(o.target_error == 0 || (o.target_error >= 1e-6 && o.target_error <= 1))) fail("target_error");
  if (!(o.time_limit == 0 || (o.time_limit >= 1e-3 && o.time_limit <= 1e9))) fail("time_limit");
  if (!length_ok(o.max_edge)) fail("max_edge");
  if (o.max_vertices > 0xFFFFFFFFull) fail("max_vertices");
  if (!(o.crease_degrees >= 0 && o.crease_degrees <= 180)) fail("crease_degrees");
  if (o.max_bounces < 1) fail("max_bounces");
  if (o.direct_samples < 1 || o.direct_samples > (1u << 20)) fail("direct_samples");
  if (o.patches_per_face < 0 || o.patches_per_face > 64) fail("patches_per_face");
  if (o.slabs < 0 || o.slabs > 64) fail("slabs");
  if (o.tile_size < 0 || o.tile_size > 4096) fail("tile_size");
  if (o.image_pixels > uint64_t(16384) * 16384) fail("image_pixels");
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
    if (!(o.sun->diameter_degrees >= 0.f && o.sun->diameter_degrees < 90.f))
      throw OptionError("sun_diameter", "must lie in [0, 90) degrees");
  }
}

}  // namespace tpde
