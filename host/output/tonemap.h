// Display colours for the solution: radiosity scaled by an automatic exposure, sRGB-encoded.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

namespace tpde {

// Exposure that maps the 95th percentile of the luminance of `values` to 1 (emitters, which the
// caller leaves out, would otherwise set it). Returns 1 when everything is black.
double auto_exposure(const std::vector<std::array<double, 3>>& values);
uint8_t srgb8(double linear);  // clamps to [0, 1], sRGB transfer curve, rounds

}  // namespace tpde
