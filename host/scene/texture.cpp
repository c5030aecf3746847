// Texture reading (stb_image), name resolution, sRGB decoding, bilinear sampling, and the
// per-vertex texture average used for radiosity (on mip levels where triangles cover many texels).
#include "scene/texture.h"

#include <stb/stb_image.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cassert>
#include <cctype>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "common/isa_clones.h"
#include "common/vec.h"
#include "scene/texture_mips.h"

namespace tpde {
namespace fs = std::filesystem;

float srgb_to_linear(uint8_t code) {
  static const std::array<float, 256> lut = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) {
      const double c = i / 255.0;
      t[i] = float(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
    }
    return t;
  }();
  return lut[code];
}

Texture make_texture(int width, int height, std::vector<uint8_t> srgb, std::string path) {
  if (width < 1 || height < 1 || srgb.size() != size_t(width) * size_t(height) * 3)
    throw std::runtime_error(path + ": texture size does not match its texels");
  Texture t;
  t.path = std::move(path);
  t.width = width, t.height = height;
  t.texels = std::move(srgb);
  double sum[3] = {0, 0, 0};
  const size_t n = size_t(width) * size_t(height);
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* p = &t.texels[3 * i];
    for (int c = 0; c < 3; ++c) sum[c] += srgb_to_linear(p[c]);
    t.grey = t.grey && p[0] == p[1] && p[0] == p[2];
  }
  for (int c = 0; c < 3; ++c) t.mean[c] = float(sum[c] / double(n));
  return t;
}

Texture load_texture(const std::string& path) {
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 3);
  if (!data) {
    const char* why = stbi_failure_reason();
    throw std::runtime_error(std::string("cannot decode (") + (why ? why : "unknown reason") + ")");
  }
  std::vector<uint8_t> texels(data, data + size_t(w) * size_t(h) * 3);
  stbi_image_free(data);
  return make_texture(w, h, std::move(texels), path);
}

namespace {

bool same_ignoring_case(const std::string& a, const std::string& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

}  // namespace

std::string resolve_texture_path(const fs::path& mtl_dir, const std::string& name) {
  std::string n = name;
  std::replace(n.begin(), n.end(), '\\', '/');
  const fs::path rel(n);
  if (rel.empty()) return {};
  const fs::path exact = rel.is_absolute() ? rel : mtl_dir / rel;
  if (is_file(exact)) return exact.string();
  fs::path at = rel.is_absolute() ? rel.root_path() : (mtl_dir.empty() ? fs::path(".") : mtl_dir);
  for (const fs::path& part : rel.relative_path()) {
    const std::string want = part.string();
    if (want == "." || want.empty()) continue;
    std::error_code ec;
    if (fs::exists(at / part, ec)) {
      at /= part;
      continue;
    }
    fs::path found;
    for (fs::directory_iterator it(at, ec), end; !ec && it != end; it.increment(ec))
      if (same_ignoring_case(it->path().filename().string(), want)) {
        found = it->path();
        break;
      }
    if (found.empty()) return {};
    at = found;
  }
  return is_file(at) ? at.string() : std::string();
}

std::array<float, 3> sample_texture(const Texture& t, float u, float v) {
  return bilinear_wrapped(t.width, t.height, t.texels.data(), u, v, srgb_to_linear);
}

namespace {

constexpr int kMaxK = 32;  // at most kMaxK^2 samples per face (vertex_reflectance)

// The midpoint rule on the k^2 similar sub-triangles of a face (texture coordinates uv) on one
// mip level: sum[0] adds the texture x at each sub-triangle's centre, sum[1] s x and sum[2] t x
// (s, t: the barycentrics of corners 1 and 2), per channel. The per-sample cost of
// vertex_reflectance: the samples' coordinates first, then their lookups in bulk (eight at a time
// with AVX2 gathers: texture_gather.h), then the sums in the samples' order. The coordinates and
// sums are compiled for AVX2 too (common/isa_clones.h), with the same result.
void midpoint_sums(const TextureMips& mip, int level, const std::array<float2, 3>& uv, int k, double sum[3][3]) {
  isa::dispatch([&]() TPDE_ISA_BODY {
    assert(k >= 1 && k <= kMaxK);
    const double du1 = uv[1].x - uv[0].x, dv1 = uv[1].y - uv[0].y, du2 = uv[2].x - uv[0].x, dv2 = uv[2].y - uv[0].y;
    double third[kMaxK], two_thirds[kMaxK];  // the centres' barycentrics, (i + 1/3) / k and (i + 2/3) / k
    for (int i = 0; i < k; ++i) {
      third[i] = (i + 1.0 / 3) / k;
      two_thirds[i] = (i + 2.0 / 3) / k;
    }
    constexpr size_t kMax = size_t(kMaxK) * kMaxK;
    double S[kMax], T[kMax];  // the sub-triangles' centres, in the rule's order
    float U[kMax], V[kMax], X[3][kMax];
    size_t n = 0;
    for (int i = 0; i < k; ++i)
      for (int j = 0; i + j < k; ++j) {
        S[n] = third[i], T[n] = third[j], ++n;
        if (i + j < k - 1) S[n] = two_thirds[i], T[n] = two_thirds[j], ++n;
      }
    for (size_t q = 0; q < n; ++q) {
      U[q] = float(uv[0].x + S[q] * du1 + T[q] * du2);
      V[q] = float(uv[0].y + S[q] * dv1 + T[q] * dv2);
    }
    float* const x[3] = {X[0], X[1], X[2]};
    bilinear_lookups(mip.texels(level), U, V, n, x);
    for (size_t q = 0; q < n; ++q)
      for (int ch = 0; ch < 3; ++ch) {
        sum[0][ch] += X[ch][q];
        sum[1][ch] += S[q] * X[ch][q];
        sum[2][ch] += T[q] * X[ch][q];
      }
  });
}

}  // namespace

std::vector<uint8_t> used_textures(const Scene& scene, const SampleMesh& m) {
  std::vector<uint8_t> used(scene.textures.size(), 0);
  for (const auto& tri : m.tris)
    if (const int32_t map = scene.materials[m.material[tri[0]]].kd_map; map >= 0) used[size_t(map)] = 1;
  return used;
}

std::vector<std::array<float, 3>> vertex_reflectance(const Scene& scene, const SampleMesh& m) {
  std::vector<std::array<float, 3>> rho(m.size());
  for (size_t v = 0; v < m.size(); ++v) rho[v] = scene.materials[m.material[v]].reflectance();
  // Mip pyramids of the textures some face uses, freed on return.
  const std::vector<uint8_t> used = used_textures(scene, m);
  std::vector<std::unique_ptr<TextureMips>> mips(scene.textures.size());
  tbb::parallel_for(size_t(0), mips.size(), [&](size_t i) {
    if (used[i]) mips[i] = std::make_unique<TextureMips>(scene.textures[i]);
  });
  // Textured vertices: sum over the triangles around each vertex of the integral of the texture
  // times the vertex's barycentric weight, by the midpoint rule on a regular subdivision of the
  // triangle into k^2 similar triangles, about one sample per texel of the finest mip level on
  // which the triangle covers at most kMaxK^2 texels. Box-filtered levels keep the mean; the blur
  // they add moves weight across the edges between a vertex's triangles, where the hat function
  // is continuous (a second-order change), and first-order only where the vertex's star ends (at
  // a mesh's edge, a crease, a material change). On plain Sponza, against kMaxK 64, the vertices'
  // rho differ at the 99th percentile by 31% with kMaxK 8, 9% with 16 and 1.7% with 32.
  // Each triangle's three weighted sums are computed in parallel, then added to its vertices in
  // triangle order: the same result whatever the thread count.
  using Sums = std::array<std::array<double, 4>, 3>;  // per corner: weighted r, g, b and the weight
  std::vector<Sums> per_face(m.tris.size());
  tbb::parallel_for(size_t(0), m.tris.size(), [&](size_t f) {
    Sums& S = per_face[f];
    for (auto& corner : S) corner = {0, 0, 0, 0};
    const auto& tri = m.tris[f];
    const Material& mat = scene.materials[m.material[tri[0]]];
    if (mat.kd_map < 0) return;
    const TextureMips& mip = *mips[size_t(mat.kd_map)];
    const float3 a = m.pos[tri[0]], b = m.pos[tri[1]], c = m.pos[tri[2]];
    const double area = 0.5 * double(length(cross(b - a, c - a)));
    if (!(area > 0)) return;
    const std::array<float2, 3>& uv = m.uv[f];
    const double du1 = uv[1].x - uv[0].x, dv1 = uv[1].y - uv[0].y, du2 = uv[2].x - uv[0].x, dv2 = uv[2].y - uv[0].y;
    const double uv_area = 0.5 * std::fabs(du1 * dv2 - dv1 * du2);
    int level = 0;
    auto texels = [&](int l) { return uv_area * mip.width(l) * mip.height(l); };
    while (level + 1 < mip.levels() && texels(level) > double(kMaxK) * kMaxK) ++level;
    const double covered = texels(level);
    const int k = std::isfinite(covered) ? int(std::clamp(std::ceil(std::sqrt(covered)), 1.0, double(kMaxK))) : kMaxK;
    // Sums of x, s x and t x over the samples (s, t: the barycentrics of corners 1 and 2); the
    // corners' weighted sums follow, and their weights are area / 3 each (the rule is exact for
    // linear functions).
    double sum[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    midpoint_sums(mip, level, uv, k, sum);
    const double w = area / (double(k) * k);
    for (int ch = 0; ch < 3; ++ch) {
      S[0][ch] = w * (sum[0][ch] - sum[1][ch] - sum[2][ch]);
      S[1][ch] = w * sum[1][ch];
      S[2][ch] = w * sum[2][ch];
    }
    for (int q = 0; q < 3; ++q) S[q][3] = area / 3;
  });
  std::vector<std::array<double, 4>> acc(m.size(), {0, 0, 0, 0});
  for (size_t f = 0; f < m.tris.size(); ++f)
    for (int q = 0; q < 3; ++q)
      for (int ch = 0; ch < 4; ++ch) acc[m.tris[f][q]][ch] += per_face[f][q][ch];
  for (size_t v = 0; v < m.size(); ++v) {
    const Material& mat = scene.materials[m.material[v]];
    if (mat.kd_map < 0) continue;
    const Texture& tex = scene.textures[size_t(mat.kd_map)];
    for (int ch = 0; ch < 3; ++ch) {
      const double avg = acc[v][3] > 0 ? acc[v][ch] / acc[v][3] : double(tex.mean[ch]);
      rho[v][ch] = float((1.0 - mat.transmit[ch]) * avg);
    }
  }
  return rho;
}

}  // namespace tpde
