// The per-vertex L1 spherical harmonics (directional.h).
#include "solve/directional.h"

#include <algorithm>
#include <cmath>

namespace tpde {

void set_directional(const VertexSums& sums, const DiscSides& sides, const DirectSides* direct, Solution& sol) {
  const size_t nv = sol.irradiance.size();
  sol.sh.assign(nv, {}), sol.sh_back.assign(nv, {});
  if (!sums.directional()) return;
  // The discs' part of each side's L1 vector, [side][axis][channel], in vertex order: a given
  // vertex's ends come before it.
  using L1 = std::array<std::array<std::array<double, 3>, 3>, 2>;
  std::vector<L1> disc(nv);
  for (size_t v = 0; v < nv; ++v) {
    for (int side = 0; side < 2; ++side) {
      const std::array<double, 3>& e = side ? sol.irradiance_back[v] : sol.irradiance[v];
      const std::array<double, 3>* e_direct = nullptr;
      if (direct && !direct->e.empty()) e_direct = side ? &direct->e_back[v] : &direct->e[v];
      L1& d = disc[v];
      if (sides.is_given(v)) {
        for (int j = 0; j < 2; ++j) {
          const uint32_t p = sides.given_from[v][size_t(j)];
          const double w = sides.given_w[v][size_t(2 * side + j)];
          for (size_t a = 0; a < 3; ++a)
            for (size_t c = 0; c < 3; ++c) d[size_t(side)][a][c] += w * disc[p][size_t(side)][a][c];
        }
        continue;
      }
      const SideSums& s = side ? sums.back[v] : sums.front[v];
      const DirSums& m = side ? sums.dir_back[v] : sums.dir[v];
      for (size_t c = 0; c < 3; ++c) {
        const double part = std::max(0.0, e[c] - (e_direct ? (*e_direct)[c] : 0.0));
        if (!(s.sum[c] > 0)) continue;
        for (size_t a = 0; a < 3; ++a) d[size_t(side)][a][c] = part * m.m[a][c] / s.sum[c];
      }
    }
  }
  for (size_t v = 0; v < nv; ++v)
    for (int side = 0; side < 2; ++side) {
      Solution::Sh1& h = side ? sol.sh_back[v] : sol.sh[v];
      h[0] = side ? sol.irradiance_back[v] : sol.irradiance[v];
      const DirSums* dd = nullptr;
      if (direct && !direct->dir.empty()) dd = side ? &direct->dir_back[v] : &direct->dir[v];
      // (1, -1), (1, 0), (1, 1): y, z, x.
      constexpr size_t axis_of[3] = {1, 2, 0};
      for (size_t k = 0; k < 3; ++k)
        for (size_t c = 0; c < 3; ++c)
          h[k + 1][c] = disc[v][size_t(side)][axis_of[k]][c] + (dd ? dd->m[axis_of[k]][c] : 0.0);
      // Light from one direction gives |L1| = L0, which the float sums of float directions can
      // pass by a rounding: held to L0, as a non-negative light's must be.
      for (size_t c = 0; c < 3; ++c) {
        const double len = std::sqrt(h[1][c] * h[1][c] + h[2][c] * h[2][c] + h[3][c] * h[3][c]);
        if (len > h[0][c] && len > 0)
          for (size_t k = 1; k < 4; ++k) h[k][c] *= std::max(0.0, h[0][c]) / len;
      }
    }
}

}  // namespace tpde
