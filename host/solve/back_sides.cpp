// Back sides from the pilot's back hits near each vertex (back_sides.h).
#include "solve/back_sides.h"

#include <tbb/parallel_for.h>

namespace tpde {

std::vector<uint8_t> back_sides(const Tracer& tracer, const std::vector<uint64_t>& back_hits, const SampleMesh& m,
                                size_t first, float radius) {
  std::vector<uint8_t> out(m.size() > first ? m.size() - first : 0, 0);
  if (back_hits.empty()) return out;
  const Scene& s = tracer.scene();
  tbb::parallel_for(size_t(first), m.size(), [&](size_t v) {
    const uint32_t mesh = m.mesh[v];
    out[v - first] = tracer.any_face_near(m.pos[v], radius,
                                          [&](uint32_t t) { return back_hits[t] > 0 && s.triangles[t].mesh == mesh; });
  });
  return out;
}

}  // namespace tpde
