// --max-edge: conforming midpoint refinement of the sample mesh. Every edge longer than the limit
// is split at its midpoint (one new vertex per edge, shared by both faces), and each face is
// re-triangulated by how many of its edges were split; repeated until every edge fits.
#include <cmath>
#include <algorithm>
#include <map>
#include <stdexcept>

#include <tpde/sample_mesh.h>
#include "common/vec.h"

namespace tpde {

void refine_max_edge(SampleMesh& m, float max_edge) {
  if (!(max_edge > 0.f)) return;
  const float limit2 = max_edge * max_edge;
  for (int round = 0; round < 64; ++round) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto split = [&](uint32_t a, uint32_t b) -> int64_t {
      float3 d = m.pos[a] - m.pos[b];
      if (dot(d, d) <= limit2) return -1;
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      uint32_t v = uint32_t(m.pos.size());
      m.pos.push_back((m.pos[key.first] + m.pos[key.second]) * 0.5f);
      m.nrm.push_back(normalize(m.nrm[a] + m.nrm[b]));
      m.mesh.push_back(m.mesh[a]);
      m.material.push_back(m.material[a]);
      mid.emplace(key, v);
      return v;
    };
    std::vector<std::array<uint32_t, 3>> next;
    next.reserve(m.tris.size() * 2);
    for (const auto& t : m.tris) {
      int64_t s[3] = {split(t[0], t[1]), split(t[1], t[2]), split(t[2], t[0])};
      int n = (s[0] >= 0) + (s[1] >= 0) + (s[2] >= 0);
      if (n == 0) {
        next.push_back(t);
      } else if (n == 3) {
        uint32_t ab = s[0], bc = s[1], ca = s[2];
        next.push_back({t[0], ab, ca});
        next.push_back({ab, t[1], bc});
        next.push_back({ca, bc, t[2]});
        next.push_back({ab, bc, ca});
      } else if (n == 1) {
        int i = s[0] >= 0 ? 0 : s[1] >= 0 ? 1 : 2;  // split edge (t[i], t[i+1])
        uint32_t a = t[i], b = t[(i + 1) % 3], c = t[(i + 2) % 3], mm = uint32_t(s[i]);
        next.push_back({a, mm, c});
        next.push_back({mm, b, c});
      } else {
        int i = s[0] < 0 ? 1 : s[1] < 0 ? 2 : 0;  // edges i and i+1 split, edge i+2 not
        uint32_t a = t[i], b = t[(i + 1) % 3], c = t[(i + 2) % 3];
        uint32_t m0 = uint32_t(s[i]), m1 = uint32_t(s[(i + 1) % 3]);
        next.push_back({m0, b, m1});
        float3 d0 = m.pos[a] - m.pos[m1], d1 = m.pos[m0] - m.pos[c];
        if (dot(d0, d0) <= dot(d1, d1)) {
          next.push_back({a, m0, m1});
          next.push_back({a, m1, c});
        } else {
          next.push_back({a, m0, c});
          next.push_back({m0, m1, c});
        }
      }
    }
    m.tris.swap(next);
    if (mid.empty()) return;
  }
  throw std::runtime_error("--max-edge: refinement did not converge in 64 rounds");
}

}  // namespace tpde
