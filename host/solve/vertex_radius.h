// A disc radius per vertex, chosen from the pilot photons (issue 15): the radius at which the
// vertex's expected squared error, noise plus smoothing bias, is least. The noise is measured by
// the pilot's crossings of a wide disc (radius r_max); the bias by a ring test on the same
// crossings: a disc's mean irradiance exceeds the vertex's by r^2/8 times the Laplacian, so the
// mean over the outer half of the wide disc (the annulus r_max/sqrt2 .. r_max) differs from the
// inner half's by r_max^2/8 times it, whatever the gradient. Pooled over the neighbouring vertices
// of the same surface (the curvature field is smooth, the pilot's noise is not; on a mesh finer
// than the wide disc, over representatives only: pilot_reps.h) and squared less its own
// variance, that gives the relative bias b(r) = beta (r / r_max)^2, and with the relative
// variance v(r) = v_max (r_max / r)^2 (N_pilot / N) the optimum r^6 = r_max^6 v_max (N_pilot / N)
// / (2 beta^2), clamped to [r_min, r_max]. A vertex the pilot shows no curvature at gets r_max; a
// shadow edge, a crease off the centre or a light's falloff shrink it. A curved surface (curvature
// k: the normals' turn per unit length along the mesh edges) adds 0.8 (k r)^2 to the bias: a disc
// on a knob or a column stays a fraction of its radius of curvature. A vertex whose wide disc
// (or, on a fine mesh, the representatives' around it) the pilot crosses fewer than 64 times (a
// dim corner of a big scene at a million photons) keeps the scene-wide rule's radius: the pilot
// cannot tell its noise there, against which any bias would be weighed.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include <tpde/options.h>
#include <tpde/sample_mesh.h>

#include "estimate/disc_clip.h"
#include "trace/segment.h"

namespace tpde {

struct RadiusBounds {
  float r_min = 0.f, r_max = 0.f;
  float r_rule = 0.f;  // the scene-wide rule's, for vertices the pilot barely reaches
};

// The bounds around the scene-wide rule's radius r0 (default_radius): [r0 / 4, 5 r0] (the upper
// one measured on the exact scenes, docs/accuracy.md: 3 r0 leaves the furnace at 2%).
RadiusBounds radius_bounds(float r0);

// The discs of radius r_max at the vertices `ids` of the mesh (clipped by the crease correction or
// whole), indexed by position in ids: the pilot's wide discs, held by the caller (the solve cuts
// them to the representatives' radii afterwards), so that the pilot holds no second copy.
using WideDiscs = std::function<const DiscClips&(const std::vector<uint32_t>& ids)>;

// The radii of mesh's vertices from the pilot's segments (pilot_photons of the run's photons,
// which are `photons` per round), estimated with the run's corrections on the CPU (so that every
// device gets the same radii) on the discs `wide` (radius bounds.r_max; the inner discs are the
// same cut to r_max / sqrt 2, clamp_clips), the lit side. The pilot estimates representatives at
// most rep_spacing r_max from every vertex (pilot_reps.h), and only theirs are asked of `wide`; a
// representative keeps its own noise and crossings, any other vertex interpolates those of the
// representatives within twice the spacing (rep_spacing < 0.5); each pools the ring tests of the
// representatives within r_max around it, and keeps its own curvature.
constexpr float kPilotRepSpacing = 0.25f;
std::vector<float> pilot_radii(const Scene& scene, const SampleMesh& mesh, const Segments& pilot,
                               uint64_t pilot_photons, uint64_t photons, RadiusBounds bounds, const Options& o,
                               int channels, const WideDiscs& wide, float rep_spacing = kPilotRepSpacing);
// The same with the wide discs of every vertex at hand (indexed by vertex).
std::vector<float> pilot_radii(const Scene& scene, const SampleMesh& mesh, const Segments& pilot,
                               uint64_t pilot_photons, uint64_t photons, RadiusBounds bounds, const Options& o,
                               int channels, const DiscClips& wide, float rep_spacing = kPilotRepSpacing);

// A radius per vertex's median, for the bucket frames' cells and the statistics.
float median_radius(std::vector<float> radii);

}  // namespace tpde
