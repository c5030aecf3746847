// Option checks in the library's own terms (OptionError names the setting and says the range in
// words) and the device grammar, parsed once into a DeviceSpec.
#include <cmath>
#include <cstdio>

#include <tpde/options.h>

namespace tpde {

DeviceSpec DeviceSpec::parse(const std::string& text) {
  DeviceSpec d;
  if (text == "auto") return d;
  if (text == "cpu") return d.kind = Kind::Cpu, d;
  if (text == "pocl") return d.kind = Kind::Pocl, d;
  d.kind = Kind::OpenCL;
  if (text == "opencl") return d.platform = d.device = -1, d;
  char tail = 0;
  if (std::sscanf(text.c_str(), "opencl:%d:%d%c", &d.platform, &d.device, &tail) == 2 && d.platform >= 0 &&
      d.device >= 0 && text.find(' ') == std::string::npos)
    return d;
  throw OptionError("device", "expected auto, cpu, pocl, opencl or opencl:P:D (P and D numbers from 0), got '" +
                                  text + "'");
}

std::string DeviceSpec::str() const {
  switch (kind) {
    case Kind::Auto: return "auto";
    case Kind::Cpu: return "cpu";
    case Kind::Pocl: return "pocl";
    case Kind::OpenCL:
      return platform < 0 ? "opencl" : "opencl:" + std::to_string(platform) + ":" + std::to_string(device);
  }
  return "?";
}

void validate(const Options& o) {
  if (o.photons == 0) throw OptionError("photons", "must be a positive whole number");
  if (!(o.radius >= 0.f) || !std::isfinite(o.radius))
    throw OptionError("radius", "must be a positive finite length in scene units (0: the default)");
  if (o.passes < 1 || uint64_t(o.passes) > o.photons)
    throw OptionError("passes", "must lie between 1 and the number of photons");
  if (!(o.max_edge >= 0.f) || !std::isfinite(o.max_edge))
    throw OptionError("max_edge", "must be a positive finite length (0: no refinement)");
  if (!(o.crease_degrees >= 0.f && o.crease_degrees <= 180.f))
    throw OptionError("crease_degrees", "must lie between 0 and 180 degrees");
  if (o.max_bounces < 1) throw OptionError("max_bounces", "must be at least 1");
  if (o.patches_per_face < 0 || o.patches_per_face > 64)
    throw OptionError("patches_per_face", "must lie between 1 and 64 (0: chosen)");
  if (o.slabs < 0 || o.slabs > 64) throw OptionError("slabs", "must lie between 1 and 64 (0: chosen)");
  if (o.tile_size < 1 || o.tile_size > 4096) throw OptionError("tile_size", "must lie between 1 and 4096");
  auto finite_nonneg = [](const std::array<float, 3>& c) {
    return c[0] >= 0.f && c[1] >= 0.f && c[2] >= 0.f && std::isfinite(c[0] + c[1] + c[2]);
  };
  auto direction = [](const std::array<float, 3>& d) {
    return std::isfinite(d[0] + d[1] + d[2]) && d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > 0.f;
  };
  if (!finite_nonneg(o.sky)) throw OptionError("sky", "the sky radiance must be finite and >= 0 in every channel");
  if (!direction(o.up)) throw OptionError("up", "must be a finite, non-zero direction");
  if (o.sun) {
    if (!direction(o.sun->direction)) throw OptionError("sun", "the direction toward the sun must be finite and non-zero");
    if (!finite_nonneg(o.sun->irradiance))
      throw OptionError("sun", "the sun's irradiance must be finite and >= 0 in every channel");
    if (!(o.sun->diameter_degrees >= 0.f && o.sun->diameter_degrees < 90.f))
      throw OptionError("sun_diameter", "must lie in [0, 90) degrees");
  }
}

}  // namespace tpde
