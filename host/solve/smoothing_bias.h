// The disc's smoothing bias at each vertex side. A disc of radius r reads the mean of E over it,
// E + (r^2 / 8) Laplacian(E) + O(r^4): the bias is that term, with the Laplacian of a quadratic
// fitted on the vertex's tangent plane to the irradiance of the side and of the same side of its
// neighbours within two edges (vertex_rings.h). The fit reads noisy estimates, so its own noise
// (from their standard errors) is taken out: each channel's bias b is shrunk to b (1 - var / b^2)
// where that is positive, 0 elsewhere, so that a flat field reads 0 rather than its noise.
#pragma once
#include <array>
#include <vector>

#include <tpde/sample_mesh.h>

#include "solve/vertex_rings.h"

namespace tpde {

struct SideBias {
  std::vector<std::array<double, 3>> front, back;  // signed, W/m^2 per channel (0 where not estimated)
};

// From each vertex's disc radius, which sides were estimated (two_sided: both), and both sides'
// irradiance and standard error, fitted over each vertex's `rings` (two_rings of `mesh`).
SideBias smoothing_bias(const SampleMesh& mesh, const VertexRings& rings, const std::vector<float>& radius,
                        const std::vector<uint8_t>& two_sided, const std::vector<std::array<double, 3>>& e,
                        const std::vector<std::array<double, 3>>& e_back, const std::vector<std::array<double, 3>>& se,
                        const std::vector<std::array<double, 3>>& se_back);

}  // namespace tpde
