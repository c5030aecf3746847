// Where rays leave a surface point: a hair off the surface, and off every face that passes
// through or next to it on the side where its free space lies (a vertex on a crease or in a
// corner), so that rounding does not decide whether such a face blocks a ray. Shared by the
// crease probes (estimate/disc_clip.cpp) and the shadow rays (trace/direct_light.cpp).
#pragma once
#include <vector>

#include <tpde/sample_mesh.h>
#include <tpde/scene.h>

namespace tpde {

// The start for the side of vertex p that unit n points to (front: the vertex normal's side),
// `near` the scene triangles around p, `inward` its direction into its own triangles
// (inward_directions), `hair` the offset, faces within acos(cos_crease) of the disc plane's
// normal left alone (they are never grazed).
float3 surface_start(const Scene& sc, const std::vector<float3>& face_n, const std::vector<uint32_t>& near, float3 p,
                     float3 n, bool front, float3 inward, float hair, float cos_crease);

// Per vertex, the unit direction from it into its own triangles, in its disc plane (zero for a
// vertex inside a surface, whose triangles surround it). Only vertices from `first` on are
// computed (the others are left zero): a refinement round asks for its new vertices alone.
std::vector<float3> inward_directions(const SampleMesh& m, size_t first = 0);

}  // namespace tpde
