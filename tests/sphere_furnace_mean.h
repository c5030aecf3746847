// The area-weighted mean irradiance over the vertices of the sphere furnace (testkit
// SphereFurnace, fronts inward, Le = 1, rho = 0.5), what it should read at the vertices' own disc
// radii, and the noise of that mean from the photon count, for the tests that hold the concave
// correction to it.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <tpde/sample_mesh.h>
#include <tpde/solution.h>

#include "testkit/scene_gen.h"

namespace tpde::test {

// The 24 x 48 facets lie inside the sphere, so a disc sees a little less of the inside than
// sphere_furnace_disc_fraction says: measured -0.07% to -0.48% of E at radii 0.05 to 0.2 (under
// 0.1% on a mesh four times finer), allowed for here.
constexpr double kSphereFacetAllowance = 0.005;

struct SphereMean {
  double got = 0, expected = 0, sigma = 0;  // as fractions of E
};

inline SphereMean sphere_furnace_mean(const Solution& s, uint64_t photons) {
  const double E = M_PI / (1 - 0.5), phi = M_PI * 4 * M_PI / double(photons);  // pi Le A / N, A ~ 4 pi
  const std::vector<double> w = vertex_areas(s.mesh);
  const size_t n = s.mesh.size();
  SphereMean m;
  double W = 0;
  for (size_t v = 0; v < n; ++v) {
    const double r = s.disc_radius[v];
    m.got += w[v] * std::max(s.irradiance[v][0], s.irradiance_back[v][0]) / E;
    m.expected += w[v] * sphere_furnace_disc_fraction(r);
    W += w[v];
  }
  // Crossings land E / phi per unit area, uniformly, and one at q adds phi / (E A_v) to the
  // fraction of every vertex v whose disc lies over q: the weighted mean's variance is
  // (phi / E) int (sum_v w_v / A_v)^2 dq / W^2, taken at 4,096 Fibonacci points.
  double integral = 0;
  const int Q = 4096;
  for (int k = 0; k < Q; ++k) {
    const double y = 1 - (k + 0.5) * 2 / Q, rho = std::sqrt(1 - y * y), a = k * M_PI * (3 - std::sqrt(5.0));
    const double q[3] = {rho * std::cos(a), y, rho * std::sin(a)};
    double c = 0;
    for (size_t v = 0; v < n; ++v) {
      const double dx = s.mesh.pos[v].x - q[0], dy = s.mesh.pos[v].y - q[1], dz = s.mesh.pos[v].z - q[2];
      const double r2 = double(s.disc_radius[v]) * s.disc_radius[v];
      if (dx * dx + dy * dy + dz * dz < r2) c += w[v] / (M_PI * r2);
    }
    integral += c * c * 4 * M_PI / Q;
  }
  m.got /= W, m.expected /= W;
  m.sigma = std::sqrt(phi / E * integral) / W;
  return m;
}

}  // namespace tpde::test
