// Re-mixing a solved result's light groups (Options::groups) without solving again: the light is
// linear in the emitters, so scaling a group's emission by k scales its part of every vertex's
// irradiance and radiosity by exactly k.
#pragma once
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "solution.h"

namespace tpde {

// Per group, by name, the factor per channel its light is multiplied by (a scale times a tint);
// groups not named keep theirs.
using GroupFactors = std::vector<std::pair<std::string, std::array<double, 3>>>;

// sol's groups scaled by `factors` and its total re-made as their sum: irradiance and radiosity
// add up, a standard error adds in quadrature (the groups' photons are their own; their shadow rays
// share samples, so this is an approximation, and each group's bar of unseen light is counted), and
// the smoothing bias, not known per group, is dropped. Throws std::invalid_argument when the re-mix
// would exceed what a float holds. Throws std::invalid_argument for a name
// that is no group of sol (or a solution without groups), saying which groups it has.
void relight(Solution& sol, const GroupFactors& factors);

}  // namespace tpde
