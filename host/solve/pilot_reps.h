// The pilot's representative vertices (issue 19): on a mesh much finer than the pilot's wide disc
// (radius r_max), neighbouring vertices' wide discs nearly coincide (two discs a quarter radius
// apart share 84% of their area), so their pilot estimates say the same thing at many times the
// cost, which on a fine mesh makes the pilot a large share of the run. The pilot therefore estimates
// only representatives: every vertex lies within `spacing` of its own, on the same scene mesh,
// with a normal within kRepMaxTiltDegrees of its own. The tilt is what makes two wide discs
// differ most: on a curved surface (the Mori knob, whose wide discs are 2.5 units against its
// 1-unit size) discs 30 degrees apart are different planes at their rims, clipped differently,
// and the radii may choose r_min for one and r_max for the other; 2 degrees moves a rim by 3.5% of the
// radius. So the flat parts of a finely meshed scene (its subdivided walls and floors) share
// representatives, a curved one mostly keeps every vertex, and on a mesh coarser than the spacing
// every vertex is its own representative: the radii are exactly those of a pilot on every vertex.
// How the other vertices use them (vertex_radius.cpp): each interpolates the noise of the
// representatives around it and pools their ring tests; copying its own representative's values
// instead drew representative-sized patches on a finely meshed floor.
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include <tpde/sample_mesh.h>

namespace tpde {

struct PilotReps {
  std::vector<uint32_t> ids;  // the representatives, in vertex order
  std::vector<uint32_t> of;   // per vertex: its representative's position in ids
};

constexpr float kRepMaxTiltDegrees = 2.f;

// Greedy, in vertex order (so the choice depends on the mesh alone): a vertex joins the nearest
// representative so far within `spacing` (strictly) that shares its mesh and whose normal is
// within acos(cos_tilt) of its own, else it becomes one. spacing <= 0: every vertex its own.
PilotReps choose_pilot_reps(const SampleMesh& m, float spacing,
                            float cos_tilt = float(std::cos(kRepMaxTiltDegrees * M_PI / 180.0)));

}  // namespace tpde
