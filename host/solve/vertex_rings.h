// Per sample vertex, the vertices within two edges of it along the mesh's triangles: the
// neighbourhood that the Sobol bars' pooling (replicate_error.h) and the smoothing-bias fit
// (smoothing_bias.h) read.
#pragma once
#include <cstdint>
#include <vector>

#include <tpde/sample_mesh.h>

namespace tpde {

struct VertexRings {
  // Vertex v's neighbourhood, itself first: ids[start[v] .. start[v + 1]).
  std::vector<uint64_t> start;
  std::vector<uint32_t> ids;
};

// Up to `most` vertices each (the first ring whole where it is larger).
VertexRings two_rings(const SampleMesh& m, size_t most = 64);

}  // namespace tpde
