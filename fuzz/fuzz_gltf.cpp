// libFuzzer harness for the glTF scene loader (tpde::load_gltf): the bytes after the first go to a
// file read as .gltf or .glb (the first byte's low bit chooses). Anything but a clean refusal
// (InputError, or another std::invalid_argument or std::runtime_error) or a scene of finite
// positions and valid indices is a bug.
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

std::string dir() { return tpde::fuzz::scratch_dir("gltf"); }

void check(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string path = dir() + (data[0] & 1 ? "/s.glb" : "/s.gltf");
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
  try {
    const tpde::LoadResult lr = tpde::load_gltf(path);
    const tpde::Scene& s = lr.scene;
    check(!s.triangles.empty());
    for (const auto& p : s.positions) check(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
    for (const auto& t : s.triangles) {
      for (uint32_t v : t.v) check(v < s.positions.size());
      check(t.material < s.materials.size());
    }
  } catch (const tpde::InputError&) {
  } catch (const std::invalid_argument&) {
  } catch (const std::runtime_error&) {
  }
  return 0;
}
