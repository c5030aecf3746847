// PLY output: per vertex position, normal, irradiance and radiosity (W/m^2 per channel) and a
// tone-mapped sRGB colour; faces as vertex_indices; written atomically (README lists every field).
#include <tpde/output.h>

#include <bit>
#include <cstring>
#include <iomanip>
#include <ostream>

#include "output/atomic_file.h"
#include "output/tonemap.h"

namespace tpde {
namespace {

static_assert(std::endian::native == std::endian::little, "binary PLY output assumes a little-endian host");

template <typename T>
void put(std::ostream& o, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  o.write(b, sizeof(T));
}

}  // namespace

void write_ply(const std::string& path, const Scene& scene, const Solution& sol, bool ascii) {
  const SampleMesh& m = sol.mesh;
  std::vector<std::array<double, 3>> lit;  // non-emitting vertices set the exposure
  for (size_t v = 0; v < m.size(); ++v)
    if (!scene.materials[m.material[v]].emits()) lit.push_back(sol.radiosity[v]);
  const double exposure = auto_exposure(lit.empty() ? sol.radiosity : lit);

  write_atomically(path, [&](std::ostream& o) {
    o << "ply\nformat " << (ascii ? "ascii" : "binary_little_endian") << " 1.0\n"
      << "comment tpde-cl: irradiance and radiosity in W/m^2 per channel, scene units\n"
      << "comment radius " << sol.stats.radius << " photons " << sol.stats.photons << "\n"
      << "element vertex " << m.size() << "\n";
    for (const char* p : {"x", "y", "z", "nx", "ny", "nz", "irradiance_r", "irradiance_g", "irradiance_b",
                          "radiosity_r", "radiosity_g", "radiosity_b"})
      o << "property float " << p << "\n";
    o << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "element face " << m.tris.size() << "\n"
      << "property list uchar int vertex_indices\nend_header\n";
    if (ascii) o << std::setprecision(9);
    for (size_t v = 0; v < m.size(); ++v) {
      float f[12] = {float(m.pos[v].x + scene.offset[0]), float(m.pos[v].y + scene.offset[1]),
                     float(m.pos[v].z + scene.offset[2]), m.nrm[v].x, m.nrm[v].y, m.nrm[v].z,
                     float(sol.irradiance[v][0]), float(sol.irradiance[v][1]), float(sol.irradiance[v][2]),
                     float(sol.radiosity[v][0]), float(sol.radiosity[v][1]), float(sol.radiosity[v][2])};
      uint8_t c[3];
      for (int k = 0; k < 3; ++k) c[k] = srgb8(sol.radiosity[v][k] * exposure);
      if (ascii) {
        for (float x : f) o << x << ' ';
        o << int(c[0]) << ' ' << int(c[1]) << ' ' << int(c[2]) << '\n';
      } else {
        for (float x : f) put(o, x);
        for (uint8_t x : c) put(o, x);
      }
    }
    for (const auto& t : m.tris) {
      if (ascii) {
        o << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
      } else {
        put(o, uint8_t(3));
        for (uint32_t i : t) put(o, int32_t(i));
      }
    }
  });
}

}  // namespace tpde
