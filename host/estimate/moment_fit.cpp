// Closed-form moments of a free region made of circular sectors, and the first row of the fit's
// inverse (moment_fit.h).
#include "estimate/moment_fit.h"

#include <array>
#include <cmath>

#include "estimate/disc_clip.h"
#include "estimate_vertex.h"

namespace tpde {

namespace {

// What each sector's moments need of its angles [a0, a1], the same for every vertex: computed
// once, so that no vertex computes its own sines and cosines.
struct SectorTerms {
  double d, dsin2, dsin, dcos,
      dsin_sq;  // a1 - a0, sin 2a1 - sin 2a0, sin a1 - sin a0, cos a0 - cos a1, sin^2 a1 - sin^2 a0
};
const std::array<SectorTerms, TP_SECTORS>& sector_terms() {
  static const std::array<SectorTerms, TP_SECTORS> t = [] {
    std::array<SectorTerms, TP_SECTORS> out{};
    for (int k = 0; k < TP_SECTORS; ++k) {
      const double a0 = sector_boundary_angle(k), a1 = sector_boundary_angle(k + 1);
      out[size_t(k)] = {a1 - a0, std::sin(2 * a1) - std::sin(2 * a0), std::sin(a1) - std::sin(a0),
                        std::cos(a0) - std::cos(a1), std::sin(a1) * std::sin(a1) - std::sin(a0) * std::sin(a0)};
    }
    return out;
  }();
  return t;
}

}  // namespace

std::array<double, 3> moment_fit_row(const std::vector<float>& rho, float r) {
  // M = [A mu mv; mu Suu Suv; mv Suv Svv], summed over the sectors: a sector of radius s between
  // angles a0 and a1 has A = s^2/2 (a1 - a0), m = s^3/3 (sin a1 - sin a0, cos a0 - cos a1),
  // S = s^4/4 (integrals of cos^2, cos sin, sin^2 over [a0, a1]).
  double A = 0, mu = 0, mv = 0, suu = 0, suv = 0, svv = 0;
  const std::array<SectorTerms, TP_SECTORS>& terms = sector_terms();
  for (int k = 0; k < TP_SECTORS; ++k) {
    const SectorTerms& a = terms[size_t(k)];
    const double s = double(rho[size_t(k)]) / double(r), s2 = s * s, s3 = s2 * s, s4 = s2 * s2;
    A += 0.5 * s2 * a.d;
    mu += s3 / 3 * a.dsin;
    mv += s3 / 3 * a.dcos;
    suu += s4 / 4 * (a.d / 2 + a.dsin2 / 4);
    svv += s4 / 4 * (a.d / 2 - a.dsin2 / 4);
    suv += s4 / 8 * a.dsin_sq;
  }
  // First row of the inverse by cofactors (M is symmetric).
  const double c00 = suu * svv - suv * suv, c01 = -(mu * svv - suv * mv), c02 = mu * suv - suu * mv;
  const double det = A * c00 + mu * c01 + mv * c02;
  // A free region under a sixteenth of the disc keeps the plain estimate over the floored area
  // (disc_clip.cpp's free_area): fitted, its first row grows as 1 / A and a stray crossing reads
  // as a sun (the Mori knob's shell, 39 W/m^2 under a lamp of radiance 1).
  if (!(A > 0) || !(det > 0) || A < M_PI / 16) return {0, 0, 0};
  const std::array<double, 3> row{c00 / det, c01 / det, c02 / det};
  if (!(fit_variance_factor(row, A) <= kMaxFitVariance)) return {0, 0, 0};
  return row;
}

double fit_variance_factor(const std::array<double, 3>& row, double area_normalised) {
  return row[0] * area_normalised;
}

}  // namespace tpde
