// map_Kd textures: sRGB decoding and bilinear, wrapping lookups; names found relative to the MTL
// and then case-insensitively; a missing texture is one warning and Kd is used; the photon walk
// reflects by the texture, not by Kd (a furnace whose texture's mean differs from its Kd,
// against pi Le / (1 - rho) with Poisson tolerances); the radiosity's rho is the texture averaged
// around each vertex (exact for a texture that varies linearly across a vertex's triangles);
// one power channel only when textures are grey too; the real scenes' textures all resolve; the
// mip levels keep the mean, and the per-vertex averages of triangles covering thousands of texels
// match dense sampling of level 0; the bulk lookups (eight lanes with AVX2 gathers, or one at a
// time) are bilinear_wrapped's values to the bit.
#include <gtest/gtest.h>
#include <stb/stb_image_write.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "accuracy_check.h"
#include "scene/texture.h"
#include "scene/texture_gather.h"
#include "scene/texture_mips.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

void write_png(const std::filesystem::path& p, int w, int h, const std::vector<uint8_t>& rgb) {
  ASSERT_NE(stbi_write_png(p.string().c_str(), w, h, 3, rgb.data(), w * 3), 0) << p;
}

std::string shared_scene(const std::string& rel) {
  auto p = std::filesystem::path(test::shared_dir()) / "scenes" / rel;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

}  // namespace

TEST(Textures, SrgbDecodingAndBilinearWrappingLookups) {
  EXPECT_FLOAT_EQ(srgb_to_linear(0), 0.f);
  EXPECT_FLOAT_EQ(srgb_to_linear(255), 1.f);
  EXPECT_NEAR(srgb_to_linear(128), 0.2158605, 1e-6);  // IEC 61966-2-1
  EXPECT_NEAR(srgb_to_linear(10), 10 / 255.0 / 12.92, 1e-7);
  // 2 x 2: row 0 (top, v near 1) black and white, row 1 (bottom) red and 128 grey.
  const Texture t = make_texture(2, 2, {0, 0, 0, 255, 255, 255, 255, 0, 0, 128, 128, 128});
  EXPECT_FALSE(t.grey);
  auto near3 = [](std::array<float, 3> a, std::array<float, 3> b) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], b[c], 1e-6) << c;
  };
  near3(sample_texture(t, 0.25f, 0.75f), {0, 0, 0});  // texel centres
  near3(sample_texture(t, 0.75f, 0.75f), {1, 1, 1});
  near3(sample_texture(t, 0.25f, 0.25f), {1, 0, 0});
  near3(sample_texture(t, 0.5f, 0.75f), {0.5f, 0.5f, 0.5f});  // between centres: linear mean
  near3(sample_texture(t, -0.25f, 0.75f), {1, 1, 1});         // wraps: u = -0.25 is u = 0.75
  near3(sample_texture(t, 3.25f, -1.25f), sample_texture(t, 0.25f, 0.75f));
  near3(sample_texture(t, 0.f, 0.75f), {0.5f, 0.5f, 0.5f});  // across the seam
  const float g = srgb_to_linear(128);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(t.mean[c], (0 + 1 + (c == 0 ? 1 : 0) + g) / 4, 1e-6);
}

TEST(Textures, NamesResolveCaseInsensitivelyAndAMissingOneWarnsOnce) {
  auto dir = test::scratch_dir("tex-names");
  std::filesystem::create_directories(dir / "maps");
  write_png(dir / "maps" / "wall.png", 1, 1, {128, 128, 128});
  write_png(dir / "floor.png", 1, 1, {255, 0, 0});
  // Windows-style names: another case, backslashes.
  test::write_file(dir / "m.mtl",
                   "newmtl lamp\nKd 0 0 0\nKe 1 1 1\n"
                   "newmtl wall\nKd 0.8 0.8 0.8\nmap_Kd MAPS\\WALL.PNG\n"
                   "newmtl floor\nKd 0.8 0.8 0.8\nmap_Kd Floor.PNG\n"
                   "newmtl gone\nKd 0.7 0.7 0.7\nmap_Kd nowhere.png\n"
                   "newmtl gone2\nKd 0.6 0.6 0.6\nmap_Kd nowhere.png\n");
  std::string obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n";
  for (const char* m : {"lamp", "wall", "floor", "gone", "gone2"})
    obj += std::string("usemtl ") + m + "\nf 1/1 2/2 3/3\n";
  LoadResult lr = load_obj(test::write_file(dir / "s.obj", obj));
  ASSERT_EQ(lr.scene.textures.size(), 2u);
  EXPECT_NEAR(lr.scene.textures[size_t(lr.scene.materials[1].kd_map)].mean[0], 0.2158605, 1e-6);
  EXPECT_EQ(lr.scene.textures[size_t(lr.scene.materials[2].kd_map)].mean[1], 0.f);
  EXPECT_EQ(lr.scene.materials[3].kd_map, -1);
  EXPECT_EQ(lr.scene.materials[4].kd_map, -1);
  int missing = 0;
  for (const auto& w : lr.warnings) missing += w.find("texture 'nowhere.png' not found") != std::string::npos;
  EXPECT_EQ(missing, 1) << "one warning per missing file";
  EXPECT_EQ(resolve_texture_path(dir, "MAPS/wall.png"), (dir / "maps" / "wall.png").string());
  EXPECT_EQ(resolve_texture_path(dir, "maps/none.png"), "");
  // An unreadable image is a warning too, and Kd is used.
  test::write_file(dir / "broken.png", "not a png");
  test::write_file(dir / "b.mtl", "newmtl lamp\nKd 0 0 0\nKe 1 1 1\nmap_Kd broken.png\n");
  LoadResult b =
      load_obj(test::write_file(dir / "b.obj", "mtllib b.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl lamp\nf 1 2 3\n"));
  EXPECT_EQ(b.scene.materials[0].kd_map, -1);
  EXPECT_TRUE(std::any_of(b.warnings.begin(), b.warnings.end(), [](const std::string& w) {
    return w.find("broken.png: texture cannot decode") != std::string::npos;
  }));
}

TEST(Textures, JpegDecodes) {
  auto dir = test::scratch_dir("tex-jpeg");
  std::vector<uint8_t> rgb(16 * 16 * 3);
  for (size_t i = 0; i < rgb.size(); i += 3) rgb[i] = 200, rgb[i + 1] = 100, rgb[i + 2] = 50;
  ASSERT_NE(stbi_write_jpg((dir / "t.jpg").string().c_str(), 16, 16, 3, rgb.data(), 95), 0);
  const Texture t = load_texture((dir / "t.jpg").string());
  EXPECT_EQ(t.width, 16);
  EXPECT_NEAR(t.mean[0], srgb_to_linear(200), 0.01);  // lossy: within a code or two
  EXPECT_NEAR(t.mean[1], srgb_to_linear(100), 0.01);
  EXPECT_NEAR(t.mean[2], srgb_to_linear(50), 0.01);
}

// Closed box, Le = 1, MTL Kd 0.8 but a grey texture of code 128 (linear 0.2159): the walk must
// reflect by the texture, E = pi / (1 - 0.2159) (with Kd it would be 5 pi).
TEST(Textures, FurnaceReflectsByTheTextureNotKd) {
  auto dir = test::scratch_dir("tex-furnace");
  write_png(dir / "grey.png", 4, 4, std::vector<uint8_t>(4 * 4 * 3, 128));
  FurnaceBox fb;
  fb.six_meshes = true;
  fb.reflectance = 0.8;
  fb.mtl_extra = "map_Kd grey.png";
  fb.uv_repeats = 3;
  write_furnace_box((dir / "box.obj").string(), fb);
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.device = DeviceSpec::parse("cpu");
  o.photons = 1000000;
  o.radius = 0.1f;
  LoadResult lr = load_obj((dir / "box.obj").string());
  ASSERT_EQ(lr.scene.textures.size(), 1u);
  const Solution sol = solve(lr.scene, o);
  EXPECT_EQ(sol.stats.channels, 1) << "grey Kd and a grey texture";
  const double rho = srgb_to_linear(128), exact = M_PI / (1 - rho);
  const double phi = M_PI * 6 * fb.size * fb.size / double(o.photons);  // rho / S = 1: powers stay equal
  test::PoissonCheck check;
  for (size_t v = 0; v < sol.mesh.size(); ++v) {
    float3 p = sol.mesh.pos[v];
    float g[3] = {1 - std::fabs(p.x), 1 - std::fabs(p.y), 1 - std::fabs(p.z)};
    std::sort(g, g + 3);
    if (g[1] <= o.radius * 1.01f) continue;  // disc reaches another wall (as in Accuracy.Furnace)
    check.add(double(sol.hits[v]), exact * sol.disc_area[v] / phi);
    EXPECT_NEAR(sol.radiosity[v][0], M_PI + rho * sol.irradiance[v][0], 1e-5 * exact);
  }
  check.finish();
}

// A floor under a lamp, textured once across its width by a 2 x 1 image (black, white): with
// bilinear wrapping lookups the reflectance is a triangle wave in u, linear between texel
// centres. Where a vertex's triangles lie within one linear piece, their hat-weighted average is
// the value at the vertex exactly (the grid's stars are centrally symmetric): B / E = f(u).
TEST(Textures, RadiosityUsesTheTextureAveragedAroundEachVertex) {
  auto dir = test::scratch_dir("tex-average");
  write_png(dir / "ramp.png", 2, 1, {0, 0, 0, 255, 255, 255});
  ObjBuilder b;
  b.material("ramp", {0.8, 0.8, 0.8});
  b.material_line("map_Kd ramp.png");
  b.material("lamp", {0, 0, 0}, {1, 0.5, 0.25});
  b.group("floor", "ramp");
  b.texcoords(1.0);
  const int res = 16;
  b.quad_facing({-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}, res, res, {0, 1, 0});
  b.texcoords(0);
  b.group("lamp", "lamp");
  b.quad_facing({-0.5, 1, -0.5}, {0.5, 1, -0.5}, {0.5, 1, 0.5}, {-0.5, 1, 0.5}, 1, 1, {0, 0, 0});
  b.write((dir / "f.obj").string());
  LoadResult lr = load_obj((dir / "f.obj").string());
  Options o;
  o.direct = Direct::Photons;  // the disc estimator alone, every bounce
  o.refine = Refine::None;     // the texture's average at the vertices as written
  o.device = DeviceSpec::parse("cpu");
  o.photons = 50000;
  const Solution sol = solve(lr.scene, o);
  EXPECT_EQ(sol.stats.channels, 3);
  auto wave = [](double u) {  // linear between the black (u = 0.25) and white (0.75) centres, wrapping
    u -= std::floor(u);
    return u < 0.25 ? 0.5 - 2 * u : u < 0.75 ? 2 * (u - 0.25) : 1 - 2 * (u - 0.75);
  };
  int checked = 0;
  for (size_t v = 0; v < sol.mesh.size(); ++v) {
    const float3 p = sol.mesh.pos[v];
    if (std::fabs(p.y - float(lr.scene.offset[1] * -1)) > 1e-4 || std::fabs(p.x) > 0.99f || std::fabs(p.z) > 0.99f)
      continue;
    const double x = p.x + lr.scene.offset[0];
    // Which u the quad's s maps to depends on its winding; find it from the texture coordinates.
    double u = 0;
    for (size_t f = 0; f < sol.mesh.tris.size(); ++f)
      for (int k = 0; k < 3; ++k)
        if (sol.mesh.tris[f][k] == v) u = sol.mesh.uv[f][k].x;
    const double h = 1.0 / res;  // the star spans u +- h
    bool one_piece = true;
    for (double kink : {0.0, 0.25, 0.75, 1.0}) one_piece = one_piece && std::fabs(u - kink) >= h - 1e-9;
    if (!one_piece || !(sol.irradiance[v][0] > 0)) continue;
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(sol.radiosity[v][c] / sol.irradiance[v][c], wave(u), 2e-5) << "x " << x << " u " << u;
    ++checked;
  }
  EXPECT_GE(checked, 100);
}

TEST(Textures, RealScenesFindTheirTextures) {
  for (const auto& [rel, textures] :
       {std::pair<const char*, size_t>{"sponza/sponza.obj", 12}, {"sibenik/sibenik.obj", 3}}) {
    const std::string p = shared_scene(rel);
    TPDE_SKIP_WITHOUT_SHARED(p);
    LoadResult lr = load_obj(p);
    for (const auto& w : lr.warnings) EXPECT_EQ(w.find("not found"), std::string::npos) << w;
    EXPECT_EQ(lr.scene.textures.size(), textures) << rel << ": each map_Kd file read once";
    EXPECT_EQ(lr.scene.texcoords.empty(), false);
    if (std::string(rel).find("sibenik") != std::string::npos) {
      // The floor (`pod`): MTL Kd 0.73, its texture 0.27 on average in linear terms.
      for (const Material& m : lr.scene.materials)
        if (m.name == "pod") {
          ASSERT_GE(m.kd_map, 0);
          const auto& mean = lr.scene.textures[size_t(m.kd_map)].mean;
          EXPECT_NEAR(luminance(mean), 0.27, 0.01);
          EXPECT_NEAR(m.kd[0], 0.734, 0.001);
        }
      for (const Material& m : lr.scene.materials)
        if (m.name == "staklo") {
          EXPECT_FLOAT_EQ(m.transmit[0], 0.5f);
        }
    }
  }
}

namespace {

// 96 x 80 (levels 48 x 40, 24 x 20, 12 x 10, 6 x 5, 3 x 2, 1 x 1: odd sizes too): red a ramp
// across (wrapping from white back to black), green a ramp down, blue 6 x 5-texel blocks;
// asymmetric, so a flipped, shifted or mis-wrapped level shows.
Texture pattern_texture() {
  const int w = 96, h = 80;
  std::vector<uint8_t> t(size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = &t[(size_t(y) * w + x) * 3];
      p[0] = uint8_t(x * 255 / (w - 1));
      p[1] = uint8_t(y * 255 / (h - 1));
      p[2] = ((x / 6 + y / 5) % 2) ? 230 : 20;
    }
  return make_texture(w, h, std::move(t));
}

// Bilinear with wrapping in double (the definition sample_texture implements).
std::array<double, 3> bilinear(const Texture& t, double u, double v) {
  const double x = (u - std::floor(u)) * t.width - 0.5, y = (1 - (v - std::floor(v))) * t.height - 0.5;
  const double fx = std::floor(x), fy = std::floor(y), ax = x - fx, ay = y - fy;
  auto at = [&](int i, int j, int c) {
    i = ((i % t.width) + t.width) % t.width, j = ((j % t.height) + t.height) % t.height;
    return double(srgb_to_linear(t.texels[(size_t(j) * t.width + i) * 3 + c]));
  };
  std::array<double, 3> out;
  for (int c = 0; c < 3; ++c)
    out[c] = (at(int(fx), int(fy), c) * (1 - ax) + at(int(fx) + 1, int(fy), c) * ax) * (1 - ay) +
             (at(int(fx), int(fy) + 1, c) * (1 - ax) + at(int(fx) + 1, int(fy) + 1, c) * ax) * ay;
  return out;
}

}  // namespace

// Every level of the pyramid keeps the texture's mean (odd sizes included), level 0 is
// sample_texture, and the last level is one texel.
TEST(Textures, MipLevelsKeepTheMean) {
  const Texture t = pattern_texture();
  const TextureMips mips(t);
  ASSERT_EQ(mips.width(mips.levels() - 1) * mips.height(mips.levels() - 1), 1);
  EXPECT_EQ(mips.width(1), 48);
  EXPECT_EQ(mips.height(5), 2);
  for (int l = 0; l < mips.levels(); ++l) {
    const int w = mips.width(l), h = mips.height(l);
    double sum[3] = {0, 0, 0};
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const auto s = mips.sample(l, (x + 0.5f) / w, 1.f - (y + 0.5f) / h);
        for (int c = 0; c < 3; ++c) sum[c] += s[c];
      }
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum[c] / (double(w) * h), t.mean[c], 2e-6) << "level " << l;
  }
  for (float u : {0.f, 0.013f, 0.5f, 0.999f, 3.7f}) EXPECT_EQ(mips.sample(0, u, 0.3f), sample_texture(t, u, 0.3f));
  // Level 1 of the red ramp: texel (x, y) is the mean of level-0 texels 2x and 2x + 1.
  const auto s = mips.sample(1, (7 + 0.5f) / 48, 0.5f);
  EXPECT_NEAR(s[0], 0.5 * (srgb_to_linear(uint8_t(14 * 255 / 95)) + srgb_to_linear(uint8_t(15 * 255 / 95))), 1e-6);
}

// vertex_reflectance on a grid whose triangles each cover ~6500 texels of the pattern (mapped
// rotated and repeating, so the fast path samples mip level 2), against the hat-weighted averages
// computed directly from level 0: 2 * 400^2 midpoint samples per triangle of the double-precision
// bilinear texture (~25 per texel). Level 2 blurs the texture by ~4 level-0 texels; across the
// edges inside a vertex's star that is second order (the hat is continuous there), at the rim of
// the grid first order. Measured: 7e-5 inside, 6e-4 at the rim (reflectances 0.1 to 0.6); the
// tolerances are ~7 times that, and a level shifted by half a texel (1.5e-3, 1.5e-2) or flipped
// (8e-3, 0.16) fails.
TEST(Textures, VertexReflectanceOfLargeTrianglesMatchesDenseSampling) {
  Scene scene;
  scene.textures.push_back(pattern_texture());
  const Texture& tex = scene.textures[0];
  Material mat;
  mat.kd_map = 0;
  scene.materials.push_back(mat);
  SampleMesh m;
  const int n = 5;                                                  // vertices per side
  const double ca = std::cos(0.4), sa = std::sin(0.4), step = 1.3;  // uv per grid step, rotated
  auto uv_of = [&](int i, int j) {
    return float2{float(0.1 + step * (ca * i - sa * j)), float(0.2 + step * (sa * i + ca * j))};
  };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.pos.push_back({float(i), float(j), 0.f});
      m.nrm.push_back({0.f, 0.f, 1.f});
      m.mesh.push_back(0);
      m.material.push_back(0);
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const uint32_t a = uint32_t(j * n + i), b = a + 1, c = a + uint32_t(n) + 1, d = a + uint32_t(n);
      m.tris.push_back({a, b, c});
      m.uv.push_back({uv_of(i, j), uv_of(i + 1, j), uv_of(i + 1, j + 1)});
      m.tris.push_back({a, c, d});
      m.uv.push_back({uv_of(i, j), uv_of(i + 1, j + 1), uv_of(i, j + 1)});
    }
  const auto rho = vertex_reflectance(scene, m);
  std::vector<std::array<double, 4>> ref(m.size(), {0, 0, 0, 0});
  const int k = 400;
  for (size_t f = 0; f < m.tris.size(); ++f) {
    const auto& uv = m.uv[f];
    auto add = [&](double s, double t) {
      const double bary[3] = {1 - s - t, s, t};
      const auto x = bilinear(tex, uv[0].x + s * (uv[1].x - uv[0].x) + t * (uv[2].x - uv[0].x),
                              uv[0].y + s * (uv[1].y - uv[0].y) + t * (uv[2].y - uv[0].y));
      for (int q = 0; q < 3; ++q) {
        for (int c = 0; c < 3; ++c) ref[m.tris[f][q]][c] += bary[q] * x[c];
        ref[m.tris[f][q]][3] += bary[q];
      }
    };
    for (int i = 0; i < k; ++i)
      for (int j = 0; i + j < k; ++j) {
        add((i + 1.0 / 3) / k, (j + 1.0 / 3) / k);
        if (i + j < k - 1) add((i + 2.0 / 3) / k, (j + 2.0 / 3) / k);
      }
  }
  double worst_inner = 0, worst_rim = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const size_t v = size_t(j * n + i);
      const bool rim = i == 0 || j == 0 || i == n - 1 || j == n - 1;
      for (int c = 0; c < 3; ++c) {
        const double want = ref[v][c] / ref[v][3], err = std::fabs(rho[v][c] - want);
        (rim ? worst_rim : worst_inner) = std::max(rim ? worst_rim : worst_inner, err);
        EXPECT_NEAR(rho[v][c], want, rim ? 5e-3 : 5e-4) << "vertex " << i << "," << j << " channel " << c;
      }
    }
  std::printf("worst |fast - dense|: inner %.2e, rim %.2e\n", worst_inner, worst_rim);
}

// The bulk lookups of texture_gather.h, both loops, against bilinear_wrapped to the bit: byte and
// float levels of sizes from 1 x 1 up, coordinates anywhere (negative, past 1, non-finite, on the
// texel centres and the last texel, where the byte gather falls back to one lane at a time),
// counts that leave tails of every length.
TEST(Textures, BulkLookupsAreBilinearWrappedToTheBit) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> any(-3.f, 3.f);
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  const float special[] = {0.f, -0.f, 1.f, 0.999999f, 1e-9f, -1e-9f, 1e30f, -1e30f, inf, -inf, nan};
  float lut[256];
  for (int i = 0; i < 256; ++i) lut[i] = srgb_to_linear(uint8_t(i));
  int avx2_runs = 0;
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {1, 7}, {5, 1}, {3, 5}, {64, 33}}) {
    std::vector<uint8_t> bytes(size_t(w) * h * 3);
    std::vector<float> floats(bytes.size());
    for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = uint8_t(rng() & 0xFF), floats[i] = any(rng);
    for (const bool srgb : {true, false}) {
      const LevelTexels L =
          srgb ? LevelTexels{w, h, bytes.data(), lut, nullptr} : LevelTexels{w, h, nullptr, nullptr, floats.data()};
      std::vector<float> u, v;
      for (float a : special)
        for (float b : special) u.push_back(a), v.push_back(b);
      for (int i = 0; i < 300; ++i) u.push_back(any(rng)), v.push_back(any(rng));
      for (int i = 0; i < 40; ++i)  // texel centres, and the bottom-right texel (the bytes' last)
        u.push_back((float(i % w) + 0.5f) / float(w)), v.push_back(1.f - (float(i % h) + 0.5f) / float(h));
      for (int i = 0; i < 9; ++i) u.push_back(1.f - 0.1f / float(w)), v.push_back(0.1f / float(h));
      for (const size_t n : {size_t(0), size_t(1), size_t(7), size_t(8), size_t(13), u.size()}) {
        for (int loop = 0; loop < 2; ++loop) {
          std::vector<float> x[3];
          for (auto& c : x) c.assign(n, -7.f);
          float* const out[3] = {x[0].data(), x[1].data(), x[2].data()};
          if (loop == 0) {
            bilinear_lookups_scalar(L, u.data(), v.data(), n, out);
          } else if (!bilinear_lookups_avx2(L, u.data(), v.data(), n, out)) {
            continue;
          } else {
            ++avx2_runs;
          }
          for (size_t q = 0; q < n; ++q) {
            const auto want = srgb ? bilinear_wrapped(w, h, bytes.data(), u[q], v[q], [&](uint8_t c) { return lut[c]; })
                                   : bilinear_wrapped(w, h, floats.data(), u[q], v[q], [](float f) { return f; });
            for (int c = 0; c < 3; ++c) {
              uint32_t a, b;
              std::memcpy(&a, &x[c][q], 4);
              std::memcpy(&b, &want[size_t(c)], 4);
              ASSERT_EQ(a, b) << (loop ? "avx2 " : "scalar ") << w << "x" << h << (srgb ? " sRGB" : " float")
                              << " lookup " << q << " of " << n << " at (" << u[q] << ", " << v[q] << ") channel " << c;
            }
          }
        }
      }
    }
  }
  if (__builtin_cpu_supports("avx2")) {
    EXPECT_GT(avx2_runs, 0);
  }
}

// The byte gather reads 4 bytes at a texel: a texture that ends where the readable memory ends
// (a protected page after it) is looked up at its last texel without a read past it.
TEST(Textures, BulkLookupsReadNoByteAfterTheTexels) {
  const size_t page = size_t(sysconf(_SC_PAGESIZE));
  void* map = mmap(nullptr, 2 * page, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(map, MAP_FAILED);
  ASSERT_EQ(mprotect(static_cast<char*>(map) + page, page, PROT_NONE), 0);
  const int w = 5, h = 3;
  uint8_t* texels = static_cast<uint8_t*>(map) + page - size_t(w) * h * 3;
  for (int i = 0; i < w * h * 3; ++i) texels[i] = uint8_t(17 * i);
  float lut[256];
  for (int i = 0; i < 256; ++i) lut[i] = srgb_to_linear(uint8_t(i));
  const LevelTexels L{w, h, texels, lut, nullptr};
  std::vector<float> u(16, 1.f - 0.1f / w), v(16, 0.1f / h), x[3];
  for (auto& c : x) c.assign(16, 0.f);
  float* const out[3] = {x[0].data(), x[1].data(), x[2].data()};
  bilinear_lookups(L, u.data(), v.data(), 16, out);
  const auto want = bilinear_wrapped(w, h, texels, u[0], v[0], [&](uint8_t c) { return lut[c]; });
  for (int c = 0; c < 3; ++c) EXPECT_EQ(x[c][15], want[size_t(c)]);
  munmap(map, 2 * page);
}
