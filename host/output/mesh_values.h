// What the mesh writers (PLY, glTF) share: the range check of the values they store as floats and
// the side of each vertex that their colours show, and whether they carry a transmittance.
#pragma once
#include <array>
#include <cfloat>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <tpde/scene.h>
#include <tpde/solution.h>

namespace tpde {

// Throws std::runtime_error, before anything is written, when a value does not fit a float.
inline void require_float_range(const Solution& sol, const std::string& format) {
  for (size_t v = 0; v < sol.mesh.size(); ++v)
    for (int c = 0; c < 3; ++c)
      if (!(std::fabs(sol.irradiance[v][c]) <= FLT_MAX && std::fabs(sol.radiosity[v][c]) <= FLT_MAX &&
            std::fabs(sol.irradiance_back[v][c]) <= FLT_MAX && std::fabs(sol.radiosity_back[v][c]) <= FLT_MAX))
        throw std::runtime_error("the radiosity at a vertex exceeds the range of the " + format +
                                 "'s floats (3.4e38): scale Ke down");
}

// The radiosity of a vertex's lit side: the side with the larger luminance (a floor whose normals
// point down shows the light it receives on its back).
inline std::array<double, 3> lit_side(const Solution& sol, size_t v) {
  const auto& f = sol.radiosity[v];
  const auto& b = sol.radiosity_back[v];
  return luminance(b) > luminance(f) ? b : f;
}

// The PLY properties of the L1 spherical harmonics (Solution::sh), in the order written: the front's
// sh1_K_C for coefficient K = 0..3 and channel C = r, g, b, then the back's back_sh1_K_C.
inline std::vector<std::string> sh_columns() {
  std::vector<std::string> out;
  for (const char* side : {"", "back_"})
    for (int k = 0; k < 4; ++k)
      for (const char* c : {"_r", "_g", "_b"}) out.push_back(std::string(side) + "sh1_" + std::to_string(k) + c);
  return out;
}

// Whether some vertex's material is thin glass: the writers then store each vertex's
// transmittance, so that a re-render sees through it as the solve's image did.
inline bool has_glass(const Scene& scene, const SampleMesh& m) {
  for (uint32_t k : m.material)
    if (scene.materials[k].transmits()) return true;
  return false;
}

}  // namespace tpde
