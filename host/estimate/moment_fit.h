// The local-linear (moment) estimate of a clipped disc. Where the free region of a disc is not
// centred on its vertex (half a disc at a crease, a quarter in a corner), the plain estimate
// sum / area is the mean irradiance over the free region, i.e. the irradiance at the region's
// centroid (0.42 r from the vertex on a half disc), not at the vertex. Fitting E(x) = a + g.x
// over the free region instead, from the sums the kernel gathers (S0 = sum of w f, S1 = sum of
// w f x / r), gives a, the irradiance at the vertex itself, without the first-order bias:
//   [A  m^T] [a]   r^2 [S0]
//   [m  S  ] [g] = --- [S1]     A, m, S: area, first and second moments of the free region in units
//                  phi                   of r (closed form per sector); phi the power unit.
// Only a = r^2/phi (c0 S0 + cu S1u + cv S1v) is needed: (c0, cu, cv) is the first row of the
// inverse, computed once per clipped side. Its variance is kappa = A c0 times that of the plain
// estimate with the same crossings (1 for a whole disc, 3.58 for a half, 8.37 for a quarter).
#pragma once
#include <array>
#include <vector>

namespace tpde {

// The fit's row for a side whose TP_SECTORS free radii are `rho` (disc radius r), in units where
// the disc has radius 1: E = (c0 S0 + cu S1u + cv S1v) * phi / r^2. {0, 0, 0} when the fit would
// cost more than kMaxFitVariance times the plain estimate's variance (a degenerate free region),
// or the region is under a sixteenth of the disc: the side then keeps the plain estimate.
std::array<double, 3> moment_fit_row(const std::vector<float>& rho, float r);

// The variance factor above which a side keeps the plain estimate. A free region that is a wedge
// of any angle stays below 9; only an irregular region (a sliver away from the vertex) exceeds it.
constexpr double kMaxFitVariance = 16.0;

// The variance factor kappa = A c0 of a fit row for a region of normalised area A.
double fit_variance_factor(const std::array<double, 3>& row, double area_normalised);

}  // namespace tpde
