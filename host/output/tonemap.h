// Display colours for the solution: radiance scaled by an exposure (automatic: an area-weighted
// percentile, so that densely meshed parts do not decide it), sRGB-encoded.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include <tpde/sample_mesh.h>

namespace tpde {

// Exposure that maps the weighted 95th percentile of the luminance of `values` to 1: the value
// below which 95% of the total weight lies. Returns 1 when everything is black.
double auto_exposure(const std::vector<std::array<double, 3>>& values, const std::vector<double>& weights);
uint8_t srgb8(double linear);  // clamps to [0, 1], sRGB transfer curve, rounds

}  // namespace tpde
