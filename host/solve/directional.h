// The L1 spherical harmonics of each vertex side's incident light (--sh; Solution::sh): the
// irradiance, and the irradiance-weighted direction the light arrives from, made of the discs'
// crossings (their weights times the directions they came from) and the shadow rays' samples.
#pragma once
#include <tpde/solution.h>

#include "estimate/pass_estimator.h"
#include "solve/sides.h"
#include "trace/direct_light.h"

namespace tpde {

// Sets sol.sh and sol.sh_back from sol.irradiance* (set_irradiance's, the shadow rays' part
// included) and the direction sums of `sums` and of `direct` (null without shadow rays). The discs'
// part of the irradiance takes the mean direction of its crossings (direction sum over sum); a
// side given from its edge's ends (DiscSides::given) takes the same mix of the ends' directional
// parts as its irradiance. So k = 0 equals the irradiance, and the L1 vector is never longer.
void set_directional(const VertexSums& sums, const DiscSides& sides, const DirectSides* direct, Solution& sol);

}  // namespace tpde
