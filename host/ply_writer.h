// Writes a solution as PLY (binary little-endian, or ASCII): per vertex position, normal,
// irradiance and radiosity (W/m^2 per channel) and a tone-mapped sRGB colour; faces as
// vertex_indices. Written atomically.
#pragma once
#include <string>

#include "pipeline.h"

namespace tpde {

void write_ply(const std::string& path, const Scene& scene, const Solution& sol, bool ascii);

}  // namespace tpde
