// libFuzzer harness: arbitrary bytes as an OBJ file (with a fixed MTL beside it) through the
// loader and, when it loads, a tiny run of the whole CPU pipeline. Anything but a clean
// InputError / invalid_argument, or a finite, complete solution, is a bug.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <tpde/load.h>
#include <tpde/load.h>
#include <tpde/solution.h>

namespace {
std::string dir() {
  static std::string d = [] {
    auto p = std::filesystem::temp_directory_path() / ("tpde-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(p);
    std::ofstream(p / "f.mtl") << "newmtl lamp\nKd 0.2 0.2 0.2\nKe 3 3 3\nnewmtl w\nKd 0.7 0.6 0.5\n";
    return p.string();
  }();
  return d;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = dir() + "/f.obj";
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  }
  try {
    tpde::LoadResult lr = tpde::load_obj(path);
    if (lr.scene.triangles.size() > 2000) return 0;  // keep each input fast
    tpde::Options o;
    o.device = DeviceSpec::parse("cpu");
    o.photons = 200;
    tpde::Solution s = tpde::solve(lr.scene, o);
    for (const auto& e : s.irradiance)
      for (double x : e)
        if (!std::isfinite(x) || x < 0) std::abort();
  } catch (const tpde::InputError&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
