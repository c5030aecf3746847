// Free regions of the discs (crease correction), probed with Embree.
#include "estimate/disc_clip.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "disc_math.h"
#include "estimate_vertex.h"
#include "trace/tracer.h"
#include "common/vec.h"

namespace tpde {
using namespace dev;
namespace {

// Angle of the direction at diamond pseudo-angle p in [0, 4] (the inverse of tp_sector's map).
double pseudo_to_angle(double p) {
  double x, y;
  if (p <= 1) x = 1 - p, y = p;
  else if (p <= 2) x = -(p - 1), y = 2 - p;
  else if (p <= 3) x = -(3 - p), y = -(p - 2);
  else x = p - 3, y = -(4 - p);
  double a = std::atan2(y, x);
  return a < 0 || (p >= 2 && a == 0) ? a + 2 * M_PI : a;
}

}  // namespace

std::vector<float4> sector_directions() {
  std::vector<float4> out(TP_SECTORS);
  for (int k = 0; k < TP_SECTORS; ++k) {
    double a0 = pseudo_to_angle(4.0 * k / TP_SECTORS), a1 = pseudo_to_angle(4.0 * (k + 1) / TP_SECTORS);
    if (k == TP_SECTORS - 1) a1 = 2 * M_PI;
    double mid = 0.5 * (a0 + a1);
    out[k] = float4{float(std::cos(mid)), float(std::sin(mid)), float(a1 - a0), 0.f};
  }
  return out;
}

DiscClips whole_discs(const SampleMesh& m, float r) {
  DiscClips c;
  c.area.assign(m.size(), float(M_PI) * r * r);
  c.offset.assign(m.size(), TP_NO_CLIP);
  return c;
}

DiscClips compute_disc_clips(const Tracer& tracer, const SampleMesh& m, float r, float crease_degrees) {
  DiscClips c = whole_discs(m, r);
  const std::vector<float4> dirs = sector_directions();
  const float cos_crease = std::cos(crease_degrees * float(M_PI) / 180.f);
  std::vector<std::vector<float>> radii(m.size());
  tbb::parallel_for(size_t(0), m.size(), [&](size_t v) {
    float3 n = m.nrm[v], u, w;
    tp_basis(n, &u, &w);
    // Probes start a hair above the surface (faces coplanar with the disc are never grazed) and a
    // hair in front of every blocking face that passes through or next to the vertex (a vertex on
    // a crease or in a corner): otherwise rounding alone would put the start in front of or
    // behind such a face, and decide whether it blocks.
    const float hair = 1e-3f * r;
    float3 o = m.pos[v] + n * hair;
    std::vector<uint32_t> near;
    tracer.faces_near(m.pos[v], 4 * hair, near);
    std::vector<float3> pushed;
    for (uint32_t f : near) {
      const float3 fn = tracer.scene().face_normal(f);
      if (!(dot(fn, fn) > 0.f) || dot(fn, n) > cos_crease) continue;
      if (dot(m.pos[v] - tracer.scene().positions[tracer.scene().triangles[f].v[0]], fn) < -4 * hair) continue;
      bool seen = false;
      for (const float3& q : pushed) seen |= dot(q, fn) > 0.9999f;
      if (seen) continue;
      pushed.push_back(fn);
      o = o + fn * hair;
    }
    std::vector<float> rho(TP_SECTORS);
    bool clipped = false;
    for (int k = 0; k < TP_SECTORS; ++k) {
      float3 d = normalize(u * dirs[k].x + w * dirs[k].y);
      rho[k] = tracer.probe_blocker(o, d, r, n, cos_crease);
      clipped |= rho[k] < r;
    }
    if (!clipped) return;
    double area = 0;
    for (int k = 0; k < TP_SECTORS; ++k) area += 0.5 * double(rho[k]) * rho[k] * dirs[k].z;
    c.area[v] = float(std::max(area, 1e-6 * M_PI * double(r) * r));  // enclosed: E = 0, not 0/0
    radii[v] = std::move(rho);
  });
  for (size_t v = 0; v < m.size(); ++v) {
    if (radii[v].empty()) continue;
    c.offset[v] = uint32_t(c.radii.size());
    c.radii.insert(c.radii.end(), radii[v].begin(), radii[v].end());
    ++c.clipped;
  }
  return c;
}

}  // namespace tpde
