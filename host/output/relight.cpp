// Light groups re-mixed into a new total (relight.h).
#include <tpde/relight.h>

#include <cfloat>
#include <cmath>
#include <stdexcept>

namespace tpde {

void relight(Solution& sol, const GroupFactors& factors) {
  auto names = [&] {
    std::string s;
    for (const Solution::Group& g : sol.groups) s += (s.empty() ? "" : ", ") + g.name;
    return s;
  };
  if (sol.groups.empty()) throw std::invalid_argument("the result holds no light groups: solve it with --groups");
  std::vector<std::array<double, 3>> f(sol.groups.size(), {1, 1, 1});
  for (const auto& [name, k] : factors) {
    size_t g = 0;
    while (g < sol.groups.size() && sol.groups[g].name != name) ++g;
    if (g == sol.groups.size())
      throw std::invalid_argument("'" + name + "' is no light group of the result; it has " + names());
    for (int c = 0; c < 3; ++c) f[g][size_t(c)] *= k[size_t(c)];
  }
  const size_t n = sol.mesh.size();
  for (auto* q : {&sol.irradiance, &sol.irradiance_back, &sol.radiosity, &sol.radiosity_back, &sol.irradiance_stderr,
                  &sol.irradiance_stderr_back})
    q->assign(n, {0, 0, 0});
  sol.irradiance_bias.clear(), sol.irradiance_bias_back.clear();
  sol.irradiance_direct.clear(), sol.irradiance_direct_back.clear();
  // The spherical harmonics are the total's, not split by group: a re-mix has none to show.
  sol.sh.clear(), sol.sh_back.clear();
  for (size_t g = 0; g < sol.groups.size(); ++g) {
    Solution::Group& G = sol.groups[g];
    for (size_t v = 0; v < n; ++v)
      for (size_t c = 0; c < 3; ++c) {
        const double k = f[g][c];
        for (auto* q : {&G.irradiance, &G.irradiance_back, &G.radiosity, &G.radiosity_back, &G.irradiance_stderr,
                        &G.irradiance_stderr_back})
          if (q->size() == n) (*q)[v][c] *= k;
        sol.irradiance[v][c] += G.irradiance[v][c], sol.irradiance_back[v][c] += G.irradiance_back[v][c];
        sol.radiosity[v][c] += G.radiosity[v][c], sol.radiosity_back[v][c] += G.radiosity_back[v][c];
        if (G.irradiance_stderr.size() == n)
          sol.irradiance_stderr[v][c] = std::hypot(sol.irradiance_stderr[v][c], G.irradiance_stderr[v][c]);
        if (G.irradiance_stderr_back.size() == n)
          sol.irradiance_stderr_back[v][c] =
              std::hypot(sol.irradiance_stderr_back[v][c], G.irradiance_stderr_back[v][c]);
      }
  }
  // The results are written as floats: a factor that takes them past that is refused here, by name.
  for (const auto* q : {&sol.radiosity, &sol.radiosity_back, &sol.irradiance, &sol.irradiance_back})
    for (const auto& x : *q)
      for (const double y : x)
        if (!(y <= double(FLT_MAX)))
          throw std::invalid_argument(
              "the re-mix exceeds what the result's floats hold (3.4e38 W/m^2): a --scale or "
              "--tint factor is too large");
}

}  // namespace tpde
