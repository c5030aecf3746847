// One round of conforming edge splitting of a sample mesh, shared by --max-edge (refine.cpp), the
// adaptive refinement (adaptive_refine.cpp) and the contact splits (contact_split.cpp): each edge
// the predicate picks is split at its midpoint, or where `where` says (one new vertex, shared by
// both faces; normal the normalised blend of its ends', mesh and material of its first end), and every face is
// re-triangulated by how many of its edges were split (1: two children, 2: three, 3: four), so the mesh stays
// conforming (no T-junctions). Texture coordinates are interpolated within each face. New vertices are numbered in the
// order the faces meet their edges: the same mesh and predicate give the same result.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include <tpde/sample_mesh.h>

namespace tpde {

// Returns the number of vertices added; with `parents`, appends each new vertex's edge ends.
// `split` is called once per face edge, from several threads at once, before m changes: it must
// be safe to call concurrently and depend on the edge alone. With `where`, a picked edge (a < b)
// is split at a + t (b - a), t = where(a, b) in (0, 1), instead of its midpoint (the same rules:
// called concurrently, once per picked edge, on the edge alone).
size_t split_edges(SampleMesh& m, const std::function<bool(uint32_t a, uint32_t b)>& split,
                   std::vector<std::array<uint32_t, 2>>* parents = nullptr,
                   const std::function<float(uint32_t a, uint32_t b)>& where = nullptr);

}  // namespace tpde
