// Where photons start: emitting triangles (Ke, one-sided along the counter-clockwise normal, or
// from both sides when asked), a
// uniform sky over the hemisphere around `up`, and a sun (uniform radiance over a small cone).
// Sources are chosen in proportion to their power (luminance). The distant ones start their
// photons on a disc of the bounding sphere's radius outside the sphere, perpendicular to the
// sampled direction (pbrt-v3's InfiniteAreaLight::Sample_Le, Jensen's photon maps), so that the
// scene shadows them; such a photon carries radiance x pi R^2 x the solid angle sampled. R is
// the bounding sphere's radius plus `reach`: the estimator's discs stick out of the sphere by
// their radius at the outermost vertices, and the light must cross all of them.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "common/cdf_search.h"

#include <tpde/options.h>
#include <tpde/scene.h>

#include "trace/photon_sampler.h"

namespace tpde {

struct DistantLights {
  std::array<float, 3> sky{0.f, 0.f, 0.f};  // radiance, W/(m^2 sr) per channel
  float3 up{0.f, 1.f, 0.f};                 // unit
  bool sun = false;
  float3 sun_dir{0.f, 1.f, 0.f};                       // unit, toward the sun
  std::array<float, 3> sun_irradiance{0.f, 0.f, 0.f};  // on a surface facing the sun
  float sun_half_angle = 0.f;                          // radians
  float reach = 0.f;                                   // how far past the bounding sphere the start discs reach
  bool any() const;
};
// The distant lights of a solve whose discs have radius `disc_radius`.
DistantLights distant_lights(const Options& o, float disc_radius = 0.f);

// A cosine-distributed direction about unit n from two uniform numbers (also the diffuse bounce).
float3 cosine_direction(float3 n, float u1, float u2);

struct Emission {
  float3 pos, dir;
  float phi[3];      // power carried per channel, in units of the total luminance power
  uint32_t tri;      // the emitting triangle, or kNoTri for a distant light
  bool sun = false;  // a distant light's photon: the sun's (else the sky's)
};

class Emitters {
 public:
  // two_sided: emitting triangles emit from both sides, each with radiance Ke (power doubled).
  Emitters(const Scene& scene, const DistantLights& lights, bool two_sided = false);
  // The start of one photon of `photons`, drawn from rng: its power is its source's divided by
  // (the source's probability x photons), in units of total_luminance().
  Emission sample(PhotonSampler& rng, uint64_t photons) const;
  double total_luminance() const { return total_lum_; }  // W
  bool empty() const { return sources_.empty(); }

 private:
  enum class Kind { Triangle, Sky, Sun };
  struct Source {
    Kind kind;
    uint32_t tri;  // Triangle only
  };
  const Scene& scene_;
  DistantLights lights_;
  std::vector<Source> sources_;
  CdfSearch pick_;  // a draw's source, by the sources' cumulative luminance power
  double total_lum_ = 0;
  float disc_radius_ = 0.f, disc_distance_ = 0.f;  // of the distant lights' start discs
  std::array<double, 3> sky_power_{}, sun_power_{};
  float cos_sun_ = 1.f;
  bool two_sided_ = false;
};

}  // namespace tpde
