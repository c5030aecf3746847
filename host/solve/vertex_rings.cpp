// The vertices within two edges of each sample vertex (vertex_rings.h).
#include "solve/vertex_rings.h"

#include <algorithm>

namespace tpde {

VertexRings two_rings(const SampleMesh& m, size_t most) {
  const size_t nv = m.size();
  std::vector<std::vector<uint32_t>> adj(nv);
  for (const auto& t : m.tris)
    for (int i = 0; i < 3; ++i) {
      adj[t[size_t(i)]].push_back(t[size_t((i + 1) % 3)]);
      adj[t[size_t(i)]].push_back(t[size_t((i + 2) % 3)]);
    }
  for (auto& a : adj) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  VertexRings r;
  r.start.reserve(nv + 1);
  r.start.push_back(0);
  std::vector<uint32_t> seen(nv, UINT32_MAX);
  for (size_t v = 0; v < nv; ++v) {
    const size_t first = r.ids.size();
    r.ids.push_back(uint32_t(v));
    seen[v] = uint32_t(v);
    for (const uint32_t u : adj[v]) seen[u] = uint32_t(v), r.ids.push_back(u);
    const size_t ring1 = r.ids.size();
    for (size_t k = first + 1; k < ring1 && r.ids.size() - first < most; ++k)
      for (const uint32_t w : adj[r.ids[k]])
        if (seen[w] != uint32_t(v) && r.ids.size() - first < most) seen[w] = uint32_t(v), r.ids.push_back(w);
    r.start.push_back(r.ids.size());
  }
  return r;
}

}  // namespace tpde
