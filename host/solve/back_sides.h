// Which vertex sides get a back-side estimate: a vertex's back side is estimated where a pilot
// photon hit a face of its own mesh from behind within a disc radius of it, not per mesh: per
// mesh, a mesh hit from behind anywhere (Sibenik is one mesh) would estimate the back of every
// vertex, and the back sides of thin solids (a roof shell over its vault) would read the light
// their discs meet outside the solid.
#pragma once
#include <cstdint>
#include <vector>

#include <tpde/sample_mesh.h>

#include "trace/tracer.h"

namespace tpde {

// Per vertex of m from `first` on: 1 where a face of the vertex's scene mesh within `radius` of it
// has back_hits (per scene triangle, TraceStats::back_hits) above zero.
std::vector<uint8_t> back_sides(const Tracer& tracer, const std::vector<uint64_t>& back_hits, const SampleMesh& m,
                                size_t first, float radius);

}  // namespace tpde
