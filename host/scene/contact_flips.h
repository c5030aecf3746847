// Edge flips toward the Delaunay triangulation where the contact splits worked. The contact
// corners and splits insert points into triangles as fans, and a fan's slivers carry a contact
// vertex's value far across its face: a render of the Mori knob drew streaks from its foot to the
// floor's corners. A flip keeps every vertex (so every estimate); an edge is flipped only between
// two triangles of one mesh and material that lie in one plane and form a convex quad, with the
// same texture coordinates at their shared corners, and only where the new edge crosses no
// contact, so no triangle comes to span one.
#pragma once
#include <cstddef>

#include <tpde/sample_mesh.h>

#include "scene/contact_split.h"

namespace tpde {

// Flips, in Lawson's order, the edges of the triangles that touch vertices [first, m.size())
// (and of those the flips make) whose two opposite angles sum to more than 180 degrees. Returns
// the flips made.
size_t flip_contact_triangles(SampleMesh& m, size_t first, const ContactFinder& f);

}  // namespace tpde
