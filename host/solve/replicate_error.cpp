// The Sobol error bars' scale from the spread between independently scrambled passes
// (replicate_error.h).
#include "solve/replicate_error.h"

#include <algorithm>
#include <cmath>

namespace tpde {

SpreadFactors spread_factors(const VertexSums& sums, const VertexRings& rings, uint64_t passes, uint64_t photons) {
  const size_t nv = sums.size();
  SpreadFactors f;
  f.front.assign(nv, 1.0), f.back.assign(nv, 1.0);
  if (passes < 2 || photons < 2 || nv == 0) return f;
  const double k = double(passes), n = double(photons);
  // Per side, the variance of its sum (all channels together) by the passes' spread and by
  // independent photons; both in the same units, so that their ratio is the Sobol gain.
  std::vector<double> spread(2 * nv), independent(2 * nv);
  for (size_t v = 0; v < nv; ++v)
    for (int side = 0; side < 2; ++side) {
      const SideSums& x = sums.side(v, side != 0);
      const auto &s = x.sum, &q = x.sq, &p = x.pass_sq;
      double a = 0, b = 0;
      for (int c = 0; c < 3; ++c) {
        a += std::max(0.0, k / (k - 1) * (p[c] - s[c] * s[c] / k));
        b += std::max(0.0, q[c] - s[c] * s[c] / n);
      }
      spread[2 * v + size_t(side)] = a, independent[2 * v + size_t(side)] = b;
    }
  // Pooled over the vertex and the vertices within two edges of it: neighbouring discs overlap
  // (their spreads are correlated), and a ring of 4 to 8 alone leaves the bars noisy.
  for (size_t v = 0; v < nv; ++v)
    for (int side = 0; side < 2; ++side) {
      double a = 0, b = 0;
      for (uint64_t i = rings.start[v]; i < rings.start[v + 1]; ++i) {
        const size_t u = rings.ids[i];
        a += spread[2 * u + size_t(side)], b += independent[2 * u + size_t(side)];
      }
      if (b > 0) (side ? f.back : f.front)[v] = std::sqrt(a / b);
    }
  return f;
}

}  // namespace tpde
