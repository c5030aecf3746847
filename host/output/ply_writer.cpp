// PLY output: per vertex position, normal, irradiance, radiosity (W/m^2 per channel) and the
// irradiance's standard error, of the side the normal points to and of the other side, the disc
// radius, the transmittance where the scene has thin glass, and a tone-mapped sRGB colour of the
// lit side; faces as vertex_indices; written atomically (docs/reference.md lists every field).
#include <tpde/output.h>

#include <bit>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <ostream>
#include <stdexcept>
#include <vector>

#include "output/atomic_file.h"
#include "output/mesh_values.h"
#include "output/tonemap.h"
#include "trace/light_groups.h"

namespace tpde {
namespace {

static_assert(std::endian::native == std::endian::little, "binary PLY output assumes a little-endian host");

// Binary records go through a buffer written in blocks, because one stream write per value (millions
// on a large mesh) is slow.
// The caller flushes the last block (a destructor must not write: a stream that throws would
// terminate the program).
class BinaryOut {
 public:
  explicit BinaryOut(std::ostream& o) : o_(o) {}
  template <typename T>
  void put(T v) {
    if (buf_.capacity() == 0) buf_.reserve(kBlock + 128);
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    buf_.insert(buf_.end(), b, b + sizeof(T));
    if (buf_.size() >= kBlock) flush();
  }
  void flush() {
    o_.write(buf_.data(), std::streamsize(buf_.size()));
    buf_.clear();
  }

 private:
  static constexpr size_t kBlock = size_t(1) << 20;
  std::ostream& o_;
  std::vector<char> buf_;
};

}  // namespace

void write_ply(std::ostream& o, const Scene& scene, const Solution& sol, bool ascii, double exposure,
               const ResultView& view) {
  const SampleMesh& m = sol.mesh;
  require_float_range(sol, "PLY");
  std::vector<std::array<double, 3>> shown(m.size());
  for (size_t v = 0; v < m.size(); ++v) shown[v] = lit_side(sol, v);
  // Colours show radiance B / pi times the exposure, as the renders do.
  const double scale = (exposure > 0 ? exposure : auto_exposure(scene, sol)) / M_PI;
  const bool glass = has_glass(scene, m);

  {
    o << "ply\nformat " << (ascii ? "ascii" : "binary_little_endian") << " 1.0\n"
      << "comment tpde-cl: irradiance and radiosity in W/m^2 per channel, scene units\n"
      << "comment radius " << sol.stats.radius << " (median; disc_radius per vertex) photons " << sol.stats.photons
      << "\n"
      << "comment exposure " << std::setprecision(17) << scale * M_PI << std::setprecision(6) << "\n";
    const std::optional<Camera>& camera = view.camera ? view.camera : scene.camera;
    if (camera) o << "comment camera " << format_camera(*camera) << "\n";
    if (view.image_exposure > 0)
      o << "comment image_exposure " << std::setprecision(17) << view.image_exposure << std::setprecision(6) << "\n";
    if (!sol.groups.empty()) {
      o << "comment light_groups";
      for (const Solution::Group& g : sol.groups) o << ' ' << g.name;
      o << "\n";
    }
    o << "element vertex " << m.size() << "\n";
    for (const char* p : {"x",
                          "y",
                          "z",
                          "nx",
                          "ny",
                          "nz",
                          "irradiance_r",
                          "irradiance_g",
                          "irradiance_b",
                          "radiosity_r",
                          "radiosity_g",
                          "radiosity_b",
                          "back_irradiance_r",
                          "back_irradiance_g",
                          "back_irradiance_b",
                          "back_radiosity_r",
                          "back_radiosity_g",
                          "back_radiosity_b",
                          "irradiance_stderr_r",
                          "irradiance_stderr_g",
                          "irradiance_stderr_b",
                          "back_irradiance_stderr_r",
                          "back_irradiance_stderr_g",
                          "back_irradiance_stderr_b",
                          "irradiance_bias_r",
                          "irradiance_bias_g",
                          "irradiance_bias_b",
                          "back_irradiance_bias_r",
                          "back_irradiance_bias_g",
                          "back_irradiance_bias_b",
                          "disc_radius"})
      o << "property float " << p << "\n";
    // Each light group's irradiance, its standard error and radiosity, both sides (relight's input).
    for (const Solution::Group& g : sol.groups) {
      for (const std::string& c : group_columns(g.name)) o << "property float " << c << "\n";
    }
    const bool sh = !sol.sh.empty();
    if (sh)
      for (const std::string& c : sh_columns()) o << "property float " << c << "\n";
    if (glass) o << "property float transmittance_r\nproperty float transmittance_g\nproperty float transmittance_b\n";
    o << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "element face " << m.tris.size() << "\n"
      << "property list uchar int vertex_indices\nend_header\n";
    if (ascii) o << std::setprecision(9);
    BinaryOut bin(o);
    for (size_t v = 0; v < m.size(); ++v) {
      const auto &e = sol.irradiance[v], &b = sol.radiosity[v], &eb = sol.irradiance_back[v],
                 &bb = sol.radiosity_back[v];
      const auto &se = sol.irradiance_stderr[v], &sb = sol.irradiance_stderr_back[v];
      static const std::array<double, 3> none{0, 0, 0};
      const auto& ib = sol.irradiance_bias.size() == m.size() ? sol.irradiance_bias[v] : none;
      const auto& ibb = sol.irradiance_bias_back.size() == m.size() ? sol.irradiance_bias_back[v] : none;
      const float f[31] = {float(m.pos[v].x + scene.offset[0]),
                           float(m.pos[v].y + scene.offset[1]),
                           float(m.pos[v].z + scene.offset[2]),
                           m.nrm[v].x,
                           m.nrm[v].y,
                           m.nrm[v].z,
                           float(e[0]),
                           float(e[1]),
                           float(e[2]),
                           float(b[0]),
                           float(b[1]),
                           float(b[2]),
                           float(eb[0]),
                           float(eb[1]),
                           float(eb[2]),
                           float(bb[0]),
                           float(bb[1]),
                           float(bb[2]),
                           float(se[0]),
                           float(se[1]),
                           float(se[2]),
                           float(sb[0]),
                           float(sb[1]),
                           float(sb[2]),
                           float(ib[0]),
                           float(ib[1]),
                           float(ib[2]),
                           float(ibb[0]),
                           float(ibb[1]),
                           float(ibb[2]),
                           sol.disc_radius.empty() ? float(sol.stats.radius) : sol.disc_radius[v]};
      const std::array<float, 3>& t = scene.materials[m.material[v]].transmit;
      uint8_t c[3];
      for (int k = 0; k < 3; ++k) c[k] = srgb8(shown[v][k] * scale);
      std::vector<float> gf;  // the groups' values, in the header's order
      for (const Solution::Group& g : sol.groups)
        for (const auto* q : {&g.irradiance, &g.irradiance_back, &g.irradiance_stderr, &g.irradiance_stderr_back,
                              &g.radiosity, &g.radiosity_back})
          for (int k = 0; k < 3; ++k) gf.push_back(float((*q)[v][size_t(k)]));
      if (sh)
        for (const auto* q : {&sol.sh, &sol.sh_back})
          for (const auto& coef : (*q)[v])
            for (double x : coef) gf.push_back(float(x));
      if (ascii) {
        for (float x : f) o << x << ' ';
        for (float x : gf) o << x << ' ';
        if (glass) o << t[0] << ' ' << t[1] << ' ' << t[2] << ' ';
        o << int(c[0]) << ' ' << int(c[1]) << ' ' << int(c[2]) << '\n';
      } else {
        for (float x : f) bin.put(x);
        for (float x : gf) bin.put(x);
        if (glass)
          for (float x : t) bin.put(x);
        for (uint8_t x : c) bin.put(x);
      }
    }
    for (const auto& t : m.tris) {
      if (ascii) {
        o << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
      } else {
        bin.put(uint8_t(3));
        for (uint32_t i : t) bin.put(int32_t(i));
      }
    }
    bin.flush();
  }
}

void write_ply(const std::string& path, const Scene& scene, const Solution& sol, bool ascii, double exposure,
               const ResultView& view) {
  write_atomically(path, [&](std::ostream& o) { write_ply(o, scene, sol, ascii, exposure, view); });
}

}  // namespace tpde
