// Error bars under Sobol photons. One scrambled Sobol run's error is smaller than the variance of
// independent photons that side_stderr's sums of squares measure (sides.h; by up to a third on
// the light over a floor, docs/accuracy.md). Its passes are scrambled independently (photon_sampler.h), so the spread
// between the passes' own sums is an honest variance; with K passes it has only K - 1 degrees of
// freedom at a vertex, so it is pooled, over the vertex and its mesh neighbours, into the ratio of
// the Sobol variance to the independent photons', and that ratio scales side_stderr's bars.
#pragma once
#include <cstdint>
#include <vector>

#include "estimate/pass_estimator.h"
#include "solve/vertex_rings.h"

namespace tpde {

// Per vertex, front and back: the factor to multiply the independent photons' standard error by
// (1 where the vertex and its neighbours saw no light).
struct SpreadFactors {
  std::vector<double> front, back;
};

// From sums over `passes` independently scrambled passes of `photons` photons in all, pooled over
// each vertex's `rings` (two_rings of the sample mesh).
SpreadFactors spread_factors(const VertexSums& sums, const VertexRings& rings, uint64_t passes, uint64_t photons);

}  // namespace tpde
