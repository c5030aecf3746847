// Contact corners. Contact lines (contact_split.h) meet at the points where an edge of one mesh
// meets a face of another: a box's vertical edge at its foot, a wall's end through a floor, a
// table leg's corner. Where such a point lies inside a triangle, the contact line turns a corner
// there that no edge split can follow (the triangle's edges cross no contact; its corner region
// is hidden, the rest lit), so a vertex is put at the point first: inside the triangle (split in
// three) or on its edge (split in two, conformingly).
#pragma once
#include <cstddef>

#include <tpde/sample_mesh.h>
#include <tpde/scene.h>

#include "scene/contact_split.h"

namespace tpde {

// Puts a vertex of m at every point where a scene edge meets a face of another mesh, in each
// triangle longer than min_edge that holds it, unless a vertex of m is already there (eight passes;
// a point in a triangle that another took this pass waits for the next). Returns the vertices added.
size_t insert_contact_corners(SampleMesh& m, const Scene& scene, const ContactFinder& f, float min_edge);

}  // namespace tpde
