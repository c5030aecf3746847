// PNG renders of a solution: Embree primary rays against the sample mesh, outgoing radiance
// B/pi interpolated from the vertices with barycentric weights (on a textured material,
// pi Le + rho(uv) E with rho from the texture at the pixel, so textures show), an exposure
// (automatic or given) and sRGB encoding through libpng. Each vertex shows the side of its disc
// that faces the camera. Thin glass adds what lies behind it times its transmitted fraction; rays
// that leave the scene see the sky above the horizon.
#include <tpde/options.h>
#include <tpde/output.h>

#include <embree3/rtcore.h>
#include <png.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/progress.h"
#include "common/vec.h"
#include "output/atomic_file.h"
#include "output/tonemap.h"
#include "scene/texture.h"
#include "solve/option_ranges.h"
#include "trace/embree_ray.h"
#include "trace/embree_scene.h"

namespace tpde {
namespace {

void png_write_to_stream(png_structp png, png_bytep data, png_size_t len) {
  static_cast<std::ostream*>(png_get_io_ptr(png))->write(reinterpret_cast<const char*>(data), std::streamsize(len));
}
void png_flush_stream(png_structp png) { static_cast<std::ostream*>(png_get_io_ptr(png))->flush(); }

// The automatic exposure of a view: auto_exposure's 95th percentile, of the radiance seen on
// surfaces that do not emit, each sample weighing alike. It is taken on a grid of
// kExposureColumns across the image, whatever its size, so a result rendered again at another size
// gets the same exposure; with nothing lit in view, the scene's (by area).
constexpr int kExposureColumns = 256;
template <class Shade>
double view_exposure(const Scene& scene, const Solution& sol, const RenderOptions& o, Shade& shade) {
  const int cols = kExposureColumns;
  const int rows = std::clamp(int(std::lround(double(cols) * o.height / o.width)), 1, 4 * cols);
  std::vector<std::array<double, 3>> seen(size_t(cols) * rows);
  std::vector<uint8_t> lit(seen.size(), 0);  // the sample's first hit is a surface that does not emit
  tbb::parallel_for(0, rows, [&](int y) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (int x = 0; x < cols; ++x) {
      double acc[3] = {0, 0, 0};
      const size_t i = size_t(y) * cols + x;
      lit[i] = shade(ctx, (x + 0.5f) / cols * 2 - 1, 1 - (y + 0.5f) / rows * 2, 1.0, acc);
      seen[i] = {acc[0], acc[1], acc[2]};
    }
  });
  std::vector<std::array<double, 3>> values;
  for (size_t i = 0; i < seen.size(); ++i)
    if (lit[i]) values.push_back(seen[i]);
  const bool any_light = std::any_of(values.begin(), values.end(), [](const auto& c) { return luminance(c) > 0; });
  return any_light ? auto_exposure(values, std::vector<double>(values.size(), 1.0))
                   : auto_exposure(scene, sol, o.shows_irradiance());
}

// Per vertex, pi times the colour of the direction its light arrives from: the luminance of L1 over
// that of L0, each axis from [-1, 1] to [0, 1] (a side without light: 0.5 grey).
std::vector<std::array<double, 3>> direction_colours(const std::vector<Solution::Sh1>& sh) {
  std::vector<std::array<double, 3>> out(sh.size());
  for (size_t v = 0; v < sh.size(); ++v) {
    const double l0 = luminance(sh[v][0]);
    const double axis[3] = {luminance(sh[v][3]), luminance(sh[v][1]), luminance(sh[v][2])};  // x, y, z
    for (int a = 0; a < 3; ++a) out[v][size_t(a)] = M_PI * (0.5 + 0.5 * (l0 > 0 ? axis[a] / l0 : 0.0));
  }
  return out;
}

}  // namespace

Image render_image(const Scene& scene, const Solution& sol, const RenderOptions& o) {
  if (!image_side().holds(o.width) || !image_side().holds(o.height))
    throw OptionError("size", "width and height: each " + image_side().span());
  const SampleMesh& m = sol.mesh;
  // Released however the render ends (a bad camera, a cancel from the monitor).
  const EmbreeScene rtc(m);
  RTCScene rs = rtc.get();

  const bool direction = o.quantity == RenderOptions::Quantity::Direction;
  if (direction && sol.sh.size() != m.size())
    throw OptionError("image-quantity", "direction needs a result solved with --sh (it holds no spherical harmonics)");
  std::vector<std::array<double, 3>> dir_front, dir_back;  // pi times the direction colour (values are divided by pi)
  if (direction) dir_front = direction_colours(sol.sh), dir_back = direction_colours(sol.sh_back);
  const auto& front = direction ? dir_front : o.shows_irradiance() ? sol.irradiance : sol.radiosity;
  const auto& back = direction ? dir_back : o.shows_irradiance() ? sol.irradiance_back : sol.radiosity_back;
  const Camera cam = o.camera ? *o.camera : default_camera(scene);
  check_camera(scene, cam);  // every ray handed to Embree must be valid
  auto relative = [&](const float3& p) {
    return float3{float(double(p.x) - scene.offset[0]), float(double(p.y) - scene.offset[1]),
                  float(double(p.z) - scene.offset[2])};
  };
  const float3 eye = relative(cam.eye), fwd = normalize(relative(cam.target) - eye);
  const float3 right = normalize(cross(fwd, cam.up)), up = cross(right, fwd);
  const float th = std::tan(0.5f * cam.fov_degrees * float(M_PI) / 180.f), aspect = float(o.width) / o.height;

  const float3 up_dir = normalize(float3{o.up[0], o.up[1], o.up[2]});
  const float step = 1e-5f * std::max(scene.radius, 1e-30f);  // past the surface, to what lies behind glass
  // The values as a result file holds them (floats), so that `tpde-cl render` of the result
  // draws what the solve's image drew.
  auto value = [](const std::vector<std::array<double, 3>>& a, uint32_t v, int ch) { return double(float(a[v][ch])); };
  // Outgoing radiance at a hit of triangle f, barycentric (bu, bv), seen along d: each vertex
  // gives the side of its disc that faces the camera.
  auto radiance_at = [&](uint32_t f, float bu, float bv, float3 d, double out[3]) {
    const auto& t = m.tris[f];
    const Material& mat = scene.materials[m.material[t[0]]];
    const double w[3] = {1.0 - bu - bv, bu, bv};
    bool seen_back[3];
    for (int k = 0; k < 3; ++k) seen_back[k] = dot(m.nrm[t[k]], d) > 0.f;
    if (o.shows_irradiance() || mat.kd_map < 0) {
      for (int ch = 0; ch < 3; ++ch) {
        out[ch] = 0;
        for (int k = 0; k < 3; ++k) out[ch] += w[k] * value(seen_back[k] ? back : front, t[k], ch) / M_PI;
      }
      return;
    }
    const auto& uv = m.uv[f];
    const std::array<float, 3> rho =
        sample_texture(scene.textures[size_t(mat.kd_map)], float(w[0] * uv[0].x + w[1] * uv[1].x + w[2] * uv[2].x),
                       float(w[0] * uv[0].y + w[1] * uv[1].y + w[2] * uv[2].y));
    // Emission shows on the face's counter-clockwise side (one-sided emitters).
    const float3 a = m.pos[t[0]], b = m.pos[t[1]], c = m.pos[t[2]];
    const bool emitting_side = dot(cross(b - a, c - a), d) <= 0.f;
    for (int ch = 0; ch < 3; ++ch) {
      double e = 0;
      for (int k = 0; k < 3; ++k) e += w[k] * value(seen_back[k] ? sol.irradiance_back : sol.irradiance, t[k], ch);
      out[ch] = ((emitting_side ? M_PI * mat.ke[ch] : 0.0) + (1.0 - mat.transmit[ch]) * rho[ch] * e) / M_PI;
    }
  };
  // The radiance seen through image point (sx, sy) in [-1, 1]^2, times `weight`, added to acc.
  // Returns whether the ray's first hit is a surface that does not emit (what sets the exposure).
  auto shade = [&](RTCIntersectContext& ctx, float sx, float sy, double weight, double acc[3]) {
    const float3 d = normalize(fwd + right * (sx * th * aspect) + up * (sy * th));
    float3 org = eye;
    double through[3] = {weight, weight, weight};  // times the glass passed
    bool lit_surface = false;
    for (int layer = 0; layer < 16; ++layer) {
      RTCRayHit rh = make_rayhit(org, d, 0.f, INFINITY);
      rtcIntersect1(rs, &ctx, &rh);
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
        if (!o.shows_irradiance() && dot(d, up_dir) > 0.f)
          for (int ch = 0; ch < 3; ++ch) acc[ch] += through[ch] * o.sky[ch];
        break;
      }
      const auto& t = m.tris[rh.hit.primID];
      const Material& mat = scene.materials[m.material[t[0]]];
      if (layer == 0) lit_surface = !mat.emits();
      double l[3];
      radiance_at(rh.hit.primID, rh.hit.u, rh.hit.v, d, l);
      for (int ch = 0; ch < 3; ++ch) acc[ch] += through[ch] * l[ch];
      if (!mat.transmits()) break;
      for (int ch = 0; ch < 3; ++ch) through[ch] *= mat.transmit[ch];
      org = org + d * (rh.ray.tfar + step);
    }
    return lit_surface;
  };
  const double exposure = o.exposure > 0 ? o.exposure : direction ? 1.0 : view_exposure(scene, sol, o, shade);

  std::vector<uint8_t> rgb(o.linear ? 0 : size_t(o.width) * o.height * 3);
  std::vector<float> linear(o.linear ? size_t(o.width) * o.height * 3 : 0);
  Progress prog("rendering", uint64_t(o.height), {o.progress, o.monitor}, "rows");
  tbb::parallel_for(0, o.height, [&](int y) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (int x = 0; x < o.width; ++x) {
      double acc[3] = {0, 0, 0};
      for (int s = 0; s < 4; ++s)  // 2 x 2 supersampling
        shade(ctx, (x + 0.25f + 0.5f * (s & 1)) / o.width * 2 - 1, 1 - (y + 0.25f + 0.5f * (s >> 1)) / o.height * 2,
              0.25, acc);
      const size_t px = (size_t(y) * o.width + x) * 3;
      for (int ch = 0; ch < 3; ++ch)
        if (o.linear)
          linear[px + ch] = float(acc[ch] * exposure);
        else
          rgb[px + ch] = srgb8(acc[ch] * exposure);
    }
    prog.add(1);
  });

  Image img;
  img.width = o.width;
  img.height = o.height;
  img.rgb = std::move(rgb);
  img.linear = std::move(linear);
  img.exposure = exposure;
  img.camera = cam;
  return img;
}

void write_png(std::ostream& out, const Image& img) {
  if (img.rgb.size() != size_t(img.width) * size_t(img.height) * 3 || img.width < 1)
    throw std::runtime_error("PNG output needs an 8-bit render (RenderOptions::linear off)");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("PNG encoding failed");
  }
  png_set_write_fn(png, &out, png_write_to_stream, png_flush_stream);
  png_set_IHDR(png, info, img.width, img.height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(png, info);
  for (int y = 0; y < img.height; ++y) png_write_row(png, &img.rgb[size_t(y) * img.width * 3]);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
}

double render_png(const std::string& path, const Scene& scene, const Solution& sol, const RenderOptions& o) {
  const Image img = render_image(scene, sol, o);
  write_atomically(path, [&](std::ostream& out) { write_png(out, img); });
  return img.exposure;
}

}  // namespace tpde
