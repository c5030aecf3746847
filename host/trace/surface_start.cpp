// Ray starts off surface points (surface_start.h).
#include "trace/surface_start.h"

#include <cmath>

#include "common/vec.h"

namespace tpde {

// Where rays leave the side of a vertex that `n` points to (the crease probes, the shadow rays): a hair off the surface
// (faces coplanar with the disc are never grazed) and a hair away from every blocking face that passes through or next
// to the vertex (a vertex on a crease or in a corner), on the side where the free region lies: otherwise rounding alone
// would put the start on one side or the other of such a face, and decide whether it blocks. That side is the one the
// wedge between the vertex's own surface and the face opens to: `inward` (the direction from the vertex into its own
// faces, in the disc plane; zero inside a surface) plus n. Where that does not tell (a face at right angles through the
// middle of a surface), the faces are taken as wound like the vertex's: the front side's region lies in front of them,
// the back side's behind. Each near face is visited once (twice over) and pushes the start only as far as it needs, a
// projection onto the half-spaces a hair off the faces: linear in the faces around the vertex, whatever their number (a
// fan of thousands of faces meeting at one point), and a face in the plane of one already handled pushes nothing.
float3 surface_start(const Scene& sc, const std::vector<float3>& face_n, const std::vector<uint32_t>& near, float3 p,
                     float3 n, bool front, float3 inward, float hair, float cos_crease) {
  float3 o = p + n * hair;
  const float3 wedge = n + inward;
  for (int sweep = 0; sweep < 2; ++sweep)
    for (uint32_t f : near) {
      float3 fn = face_n[f];
      if (!(dot(fn, fn) > 0.f) || std::fabs(dot(fn, n)) > cos_crease) continue;  // (anti)parallel: never grazed
      const float side = dot(wedge, fn);
      if (side < -1e-3f || (!(side > 1e-3f) && !front)) fn = fn * -1.f;
      const float3 a = sc.positions[sc.triangles[f].v[0]];
      if (dot(p - a, fn) < -4 * hair) continue;  // the vertex lies well on the other side of this face
      const float dist = dot(o - a, fn);
      if (dist < hair) o = o + fn * (hair - dist);
    }
  return o;
}

std::vector<float3> inward_directions(const SampleMesh& m, size_t first) {
  std::vector<float3> in(m.size(), float3{0, 0, 0});
  std::vector<float> weight(m.size(), 0.f);
  for (const auto& t : m.tris) {
    if (t[0] < first && t[1] < first && t[2] < first) continue;
    const float3 c = (m.pos[t[0]] + m.pos[t[1]] + m.pos[t[2]]) * (1.f / 3.f);
    const float w = length(cross(m.pos[t[1]] - m.pos[t[0]], m.pos[t[2]] - m.pos[t[0]]));  // by area
    for (uint32_t v : t) {
      if (v < first) continue;
      const float3 d = c - m.pos[v];
      const float l = length(d);
      if (!(l > 0.f)) continue;
      in[v] = in[v] + d * (w / l);
      weight[v] += w;
    }
  }
  for (size_t v = first; v < m.size(); ++v) {
    const float3 d = in[v] - m.nrm[v] * dot(in[v], m.nrm[v]);
    // Triangles all around (a vertex inside a surface) cancel out: no direction.
    in[v] = length(d) > 0.25f * weight[v] ? normalize(d) : float3{0, 0, 0};
  }
  return in;
}

}  // namespace tpde
