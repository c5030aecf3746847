// Emitter selection by power and the start of each photon: a point and a cosine direction on an
// emitting triangle, or a direction of the sky or the sun and a point on the disc that faces it.
#include "trace/emitters.h"

#include <algorithm>
#include <cmath>

#include "common/vec.h"
#include "disc_math.h"
#include "trace/segment.h"

namespace tpde {
namespace {

float3 unit3(const std::array<float, 3>& a) { return normalize(float3{a[0], a[1], a[2]}); }

// Direction at polar angle acos(cos_t) and azimuth 2 pi u about unit axis a.
float3 around(float3 a, float cos_t, float u) {
  float3 t, b;
  dev::tp_basis(a, &t, &b);
  const float sin_t = std::sqrt(std::max(0.f, 1.f - cos_t * cos_t)), phi = 2.f * float(M_PI) * u;
  return normalize(t * (sin_t * std::cos(phi)) + b * (sin_t * std::sin(phi)) + a * cos_t);
}

}  // namespace

bool DistantLights::any() const {
  return sky[0] > 0.f || sky[1] > 0.f || sky[2] > 0.f ||
         (sun && (sun_irradiance[0] > 0.f || sun_irradiance[1] > 0.f || sun_irradiance[2] > 0.f));
}

DistantLights distant_lights(const Options& o, float disc_radius) {
  DistantLights d;
  d.reach = disc_radius;
  d.sky = o.sky;
  d.up = unit3(o.up);
  if (o.sun) {
    d.sun = true;
    d.sun_dir = unit3(o.sun->direction);
    d.sun_irradiance = o.sun->irradiance;
    d.sun_half_angle = 0.5f * o.sun->diameter_degrees * float(M_PI) / 180.f;
  }
  return d;
}

float3 cosine_direction(float3 n, float u1, float u2) {
  float3 t, b;
  dev::tp_basis(n, &t, &b);
  float r = std::sqrt(u1), phi = 2.f * float(M_PI) * u2;
  float z = std::sqrt(std::max(0.f, 1.f - u1));
  return normalize(t * (r * std::cos(phi)) + b * (r * std::sin(phi)) + n * z);
}

Emitters::Emitters(const Scene& scene, const DistantLights& lights, bool two_sided)
    : scene_(scene), lights_(lights), two_sided_(two_sided) {
  std::vector<double> cdf;  // cumulative luminance power of the sources so far
  for (uint32_t i = 0; i < scene.triangles.size(); ++i) {
    const Material& m = scene.materials[scene.triangles[i].material];
    if (!m.emits()) continue;
    // In double: Ke up to 1e38 times any area.
    const double lum =
        (0.2126 * m.ke[0] + 0.7152 * m.ke[1] + 0.0722 * m.ke[2]) * M_PI * scene.area(i) * (two_sided ? 2.0 : 1.0);
    if (!(lum > 0)) continue;
    total_lum_ += lum;
    sources_.push_back({Kind::Triangle, i});
    cdf.push_back(total_lum_);
  }
  // Start discs: radius just over the bounding sphere's and the estimator's discs (every line
  // that can meet the scene or cross a disc crosses it), placed outside the sphere.
  disc_radius_ = (std::max(scene.radius, 1e-30f) + std::max(lights.reach, 0.f)) * 1.0001f;
  disc_distance_ = 1.05f * disc_radius_;
  const double disc_area = M_PI * double(disc_radius_) * double(disc_radius_);
  auto add = [&](Kind k, const std::array<double, 3>& power) {
    const double lum = 0.2126 * power[0] + 0.7152 * power[1] + 0.0722 * power[2];
    if (!(lum > 0)) return;
    total_lum_ += lum;
    sources_.push_back({k, kNoTri});
    cdf.push_back(total_lum_);
  };
  // Sky: radiance L from every direction of the hemisphere (2 pi sr) through the disc.
  for (int c = 0; c < 3; ++c) sky_power_[c] = double(lights.sky[c]) * disc_area * 2.0 * M_PI;
  add(Kind::Sky, sky_power_);
  if (lights.sun) {
    // Radiance E / (pi sin^2 a) over a cone of half-angle a (solid angle 2 pi (1 - cos a)) gives
    // irradiance E on a surface facing the sun; through the disc that is E pi R^2 2 / (1 + cos a).
    cos_sun_ = std::cos(lights.sun_half_angle);
    for (int c = 0; c < 3; ++c) sun_power_[c] = double(lights.sun_irradiance[c]) * disc_area * 2.0 / (1.0 + cos_sun_);
    add(Kind::Sun, sun_power_);
  }
  pick_ = CdfSearch(std::move(cdf));
}

Emission Emitters::sample(PhotonSampler& rng, uint64_t photons) const {
  // Powers in units of the total luminance power: a source's share p_lum of it, drawn with that
  // probability, carries power / p_lum per photon, divided by the photon count.
  const double photon_lum = 1.0 / double(photons);
  double u = double(rng.next_u64() >> 11) * 0x1.0p-53 * total_lum_;
  const size_t e = std::min(pick_.upper_bound(u), sources_.size() - 1);
  const std::vector<double>& cdf = pick_.cdf();
  const double p_lum = cdf[e] - (e ? cdf[e - 1] : 0.0);
  const Source& src = sources_[e];
  Emission em;
  em.tri = src.tri;
  if (src.kind == Kind::Triangle) {
    // Uniform point, cosine direction about the normal.
    const Triangle& T = scene_.triangles[src.tri];
    const Material& m = scene_.materials[T.material];
    float su = std::sqrt(rng.next_float()), u2 = rng.next_float();
    float3 a = scene_.positions[T.v[0]], bb = scene_.positions[T.v[1]], cc = scene_.positions[T.v[2]];
    em.pos = a * (1.f - su) + bb * (su * (1.f - u2)) + cc * (su * u2);
    float3 n = scene_.face_normal(src.tri);
    if (two_sided_ && rng.next_float() < 0.5f) n = n * -1.f;
    em.dir = cosine_direction(n, rng.next_float(), rng.next_float());
    const double area = scene_.area(src.tri) * (two_sided_ ? 2.0 : 1.0);
    for (int ch = 0; ch < 3; ++ch) em.phi[ch] = float(M_PI * m.ke[ch] * area / p_lum * photon_lum);
    return em;
  }
  // A direction w toward the light: uniform over the sky's hemisphere or the sun's cone; then a
  // uniform point on the disc facing w, outside the bounding sphere; the photon travels along -w.
  const float u1 = rng.next_float(), u2 = rng.next_float();
  const float3 w =
      src.kind == Kind::Sky ? around(lights_.up, u1, u2) : around(lights_.sun_dir, 1.f - u1 * (1.f - cos_sun_), u2);
  float3 t, b;
  dev::tp_basis(w, &t, &b);
  const float rr = disc_radius_ * std::sqrt(rng.next_float()), psi = 2.f * float(M_PI) * rng.next_float();
  em.pos = w * disc_distance_ + t * (rr * std::cos(psi)) + b * (rr * std::sin(psi));
  em.dir = w * -1.f;
  em.sun = src.kind == Kind::Sun;
  const std::array<double, 3>& power = src.kind == Kind::Sky ? sky_power_ : sun_power_;
  for (int ch = 0; ch < 3; ++ch) em.phi[ch] = float(power[ch] / p_lum * photon_lum);
  return em;
}

}  // namespace tpde
