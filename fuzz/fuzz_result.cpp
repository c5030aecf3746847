// libFuzzer harness for the result readers (`tpde-cl render`, tpde::read_result): the bytes after
// the first go to a file read as a PLY, .gltf or .glb result (the first byte modulo 3 chooses),
// then a result that reads is rendered small. Anything but a clean refusal (InputError, or another
// std::invalid_argument or std::runtime_error) or a finite result and a complete image is a bug.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <tpde/tpde.h>

#include "fuzz_util.h"

namespace {

std::string dir() { return tpde::fuzz::scratch_dir("result"); }

void check(bool ok) {
  if (!ok) std::abort();
}

void check_finite(const std::vector<std::array<double, 3>>& values, size_t n) {
  check(values.size() == n);
  for (const auto& e : values)
    for (double x : e) check(std::isfinite(x));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* ext[3] = {".ply", ".gltf", ".glb"};
  const std::string path = dir() + "/r" + ext[data[0] % 3];
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
  try {
    const tpde::SavedResult r = tpde::read_result(path);
    const size_t n = r.scene.positions.size();
    check(n > 0 && !r.scene.triangles.empty() && r.solution.mesh.size() == n);
    for (const auto& p : r.scene.positions) check(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
    for (const auto& t : r.scene.triangles)
      for (uint32_t v : t.v) check(v < n);
    check(std::isfinite(r.scene.radius) && r.scene.radius > 0);
    check(r.exposure == 0 || (r.exposure >= 1e-30 && r.exposure <= 1e30));
    check_finite(r.solution.irradiance, n), check_finite(r.solution.radiosity, n);
    check_finite(r.solution.irradiance_back, n), check_finite(r.solution.radiosity_back, n);
    if (r.scene.triangles.size() > 2000) return 0;  // keep each input fast
    tpde::RenderOptions o;
    o.width = 16, o.height = 12, o.progress = false;
    o.camera = r.scene.camera ? *r.scene.camera : tpde::default_camera(r.scene);
    tpde::check_camera(r.scene, *o.camera);
    o.exposure = r.exposure;
    const tpde::Image img = tpde::render_image(r.scene, r.solution, o);
    check(img.rgb.size() == size_t(16 * 12 * 3));
  } catch (const tpde::InputError&) {
  } catch (const std::invalid_argument&) {  // OptionError: a camera the file holds that cannot be traced
  } catch (const std::runtime_error&) {
  }
  return 0;
}
