// The output mesh whose vertices are the estimator's sample points: one vertex per distinct
// (position, normal, material) within a mesh. Normals come from `vn` when the OBJ gives them,
// otherwise from the faces around the position whose normals lie within the crease angle.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "scene.h"

namespace tpde {

struct SampleMesh {
  std::vector<float3> pos;                    // relative to Scene::offset, like the scene
  std::vector<float3> nrm;                    // unit
  std::vector<uint32_t> mesh;                 // scene mesh of each vertex
  std::vector<uint32_t> material;             // material of each vertex
  std::vector<std::array<uint32_t, 3>> tris;  // counter-clockwise
  std::vector<std::array<float2, 3>> uv;      // per triangle, its corners' texture coordinates (0 without vt)
  size_t size() const { return pos.size(); }
  // Per vertex: the sum of its triangles' counter-clockwise normals, weighted by area (the side
  // the winding calls the front; nrm may disagree where the file's vn does).
  std::vector<float3> winding_normals() const;
};

// Per vertex of `m`, a third of the area of each of its triangles (they sum to the mesh's area):
// the weights of area-weighted figures (the exposure, the error summary).
std::vector<double> vertex_areas(const SampleMesh& m);

// `duplicates`, where given, counts the faces left out for repeating another face's corners.
SampleMesh build_sample_mesh(const Scene& scene, float crease_degrees = 30.f, size_t* duplicates = nullptr);

// Splits edges at their midpoints (conformingly) until no edge is longer than max_edge; texture
// coordinates are interpolated within each triangle. Throws std::runtime_error, before a round
// that could make more than max_vertices vertices, instead.
void refine_max_edge(SampleMesh& m, float max_edge, size_t max_vertices = SIZE_MAX);

}  // namespace tpde
