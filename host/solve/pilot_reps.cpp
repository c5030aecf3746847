// The pilot's representative vertices (pilot_reps.h): a hash grid of cells `spacing` wide holds
// the representatives chosen so far; each vertex looks through the 27 cells around its own.
#include "solve/pilot_reps.h"

#include <cmath>
#include <numeric>
#include <unordered_map>

#include "common/vec.h"

namespace tpde {

PilotReps choose_pilot_reps(const SampleMesh& m, float spacing, float cos_tilt) {
  const size_t n = m.size();
  PilotReps p;
  p.of.resize(n);
  if (!(spacing > 0.f)) {
    p.ids.resize(n);
    std::iota(p.ids.begin(), p.ids.end(), 0u);
    std::iota(p.of.begin(), p.of.end(), 0u);
    return p;
  }
  auto cell_of = [&](float x) { return int64_t(std::floor(double(x) / double(spacing))); };
  // 21 bits per axis: cells further out than 2^20 from the origin share keys, which only costs
  // a few more distance tests.
  auto key = [](int64_t x, int64_t y, int64_t z) {
    return uint64_t(x & 0x1FFFFF) | uint64_t(y & 0x1FFFFF) << 21 | uint64_t(z & 0x1FFFFF) << 42;
  };
  std::unordered_map<uint64_t, std::vector<uint32_t>> grid;  // cell -> positions in p.ids
  const float s2 = spacing * spacing;
  for (size_t v = 0; v < n; ++v) {
    const float3 x = m.pos[v];
    const int64_t cx = cell_of(x.x), cy = cell_of(x.y), cz = cell_of(x.z);
    uint32_t best = UINT32_MAX;
    float best_d2 = s2;
    for (int64_t dz = -1; dz <= 1; ++dz)
      for (int64_t dy = -1; dy <= 1; ++dy)
        for (int64_t dx = -1; dx <= 1; ++dx) {
          const auto it = grid.find(key(cx + dx, cy + dy, cz + dz));
          if (it == grid.end()) continue;
          for (const uint32_t k : it->second) {
            const uint32_t j = p.ids[k];
            if (m.mesh[j] != m.mesh[v] || dot(m.nrm[j], m.nrm[v]) < cos_tilt) continue;
            const float3 d = m.pos[j] - x;
            const float d2 = dot(d, d);
            if (d2 < best_d2 || (d2 == best_d2 && best != UINT32_MAX && k < best)) best = k, best_d2 = d2;
          }
        }
    if (best == UINT32_MAX) {
      best = uint32_t(p.ids.size());
      p.ids.push_back(uint32_t(v));
      grid[key(cx, cy, cz)].push_back(best);
    }
    p.of[v] = best;
  }
  return p;
}

}  // namespace tpde
