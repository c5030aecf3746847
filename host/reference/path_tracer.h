// The project's independent reference: irradiance at points on a scene's surfaces by path
// tracing with next-event estimation. It shares the loaded scene, the light definitions and
// Embree with the estimator and nothing else (no photons, buckets or discs), so that the
// estimator can be measured against it on real scenes (bench/real_accuracy.sh, `tpde-cl
// reference`).
//
// E(x, n) = integral of L_in cos over the hemisphere of n. Each path estimates it as: at each
// diffuse vertex, one light sample (area emitters by power, multiple importance sampling against
// the cosine direction with the power heuristic; the sun in its cone), then a cosine-weighted
// direction whose hit adds its emission (MIS-weighted) and continues with throughput times the
// reflectance there (Kd or the texture, on the side the path arrives from, as the photons
// reflect); a path that leaves the scene upward sees the sky. Thin glass passes a path straight
// through with its transmittance (chosen against reflection by luminance, as the photons do),
// and shadow rays through it carry its transmittance. Russian roulette after three bounces.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include <tpde/scene.h>

#include "common/rng.h"
#include "trace/embree_scene.h"
#include "trace/emitters.h"

namespace tpde {

class Progress;

// A point on a surface and the unit normal of the side whose irradiance is wanted.
struct ReferencePoint {
  float3 pos, normal;
};

// The mean of a point's path estimates and its standard error (per channel, W/m^2).
struct ReferenceValue {
  std::array<double, 3> e{0, 0, 0}, se{0, 0, 0};
};

class ReferenceTracer {
 public:
  // two_sided_emitters: emitting faces radiate Ke from both sides (tpde-cl --two-sided-emitters).
  ReferenceTracer(const Scene& scene, const DistantLights& lights, bool two_sided_emitters = false);

  // E at every point from `paths` paths each; point i's paths draw from streams of (seed, i), so
  // the values do not depend on the thread count.
  std::vector<ReferenceValue> irradiance(const std::vector<ReferencePoint>& points, uint64_t paths, uint64_t seed,
                                         Progress* progress = nullptr) const;

  // One path's estimate of E at x on the side of unit normal n.
  std::array<double, 3> sample(float3 x, float3 n, Rng& rng) const;

  // How far rays start off a surface: 1e-5 of the bounding-sphere radius.
  float hair() const { return hair_; }

 private:
  struct Hit {
    bool found = false;
    uint32_t tri = 0;
    float t = 0, u = 0, v = 0;
  };
  Hit intersect(float3 o, float3 d, float tfar) const;
  // The fraction of light passing from o along d up to tfar (INFINITY: out of the scene) through
  // thin glass; 0 when an opaque face is in the way.
  std::array<float, 3> transmittance(float3 o, float3 d, float tfar) const;
  std::array<float, 3> reflectance(uint32_t tri, float u, float v) const;
  // The probability density, in solid angle at a point distance d away, of the light sample
  // landing on emitter triangle tri at cosine cos_y to the direction.
  double light_pdf(uint32_t tri, float d, float cos_y) const;
  // One light sample at (x, n): the area emitters' and the sun's contribution to E.
  std::array<double, 3> direct(float3 x, float3 n, Rng& rng) const;

  const Scene& scene_;
  EmbreeScene rtc_;
  DistantLights lights_;
  bool two_sided_;
  float hair_;
  bool glass_ = false;              // some material transmits: shadow rays look through it
  std::vector<float3> fn_;          // face normals
  std::vector<uint32_t> emitters_;  // emitting triangles
  std::vector<double> emit_cdf_;    // their cumulative luminance power
  std::vector<double> emit_prob_;   // per scene triangle: its probability of being sampled
  double emit_total_ = 0;
  float cos_sun_ = 1.f;
};

}  // namespace tpde
