// The brute-force oracle the tests check the CPU and OpenCL paths against: every segment against
// every disc, in double precision, no acceleration, no pre-test. Deliberately simple.
#pragma once
#include <cmath>
#include <vector>

#include "trace/segment.h"

namespace tpde::oracle {

struct D3 {
  double x, y, z;
};
inline D3 sub(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline double dot(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// Outcome of one segment against one disc, with how far it is from flipping: `margin` is the
// smallest distance (in scene units) by which any of the conditions holds or fails; `point`, for a
// hit, where the segment crosses the disc (scene coordinates).
struct Crossing {
  bool hit;
  double margin;
  D3 point{0, 0, 0};
};

// Front-side crossing between origin and first hit: the definition in kernels/disc_math.h.
inline Crossing crossing(const Segment& s, D3 c, D3 n, double r, double eps) {
  D3 o{s.o[0], s.o[1], s.o[2]}, d{s.d[0], s.d[1], s.d[2]};
  D3 oc = sub(o, c);
  double dn = dot(d, n);
  if (!(dn < 0)) return {false, INFINITY};
  double so = dot(oc, n);
  double se = so + double(s.t1) * dn;
  double m = std::min(std::fabs(so - eps), std::fabs(se - eps));
  if (!(so > eps) || se > eps) return {false, m};
  double t = so / -dn;
  D3 q{oc.x + t * d.x, oc.y + t * d.y, oc.z + t * d.z};
  double dist = std::sqrt(dot(q, q));
  return {dist < r, std::min(m, std::fabs(dist - r)), D3{c.x + q.x, c.y + q.y, c.z + q.z}};
}

struct VertexResult {
  int hits = 0;
  int ambiguous = 0;  // crossings within `tie` of flipping: rounding may decide them either way
  double sum[3] = {0, 0, 0};
};

inline VertexResult estimate(const Segments& segs, D3 c, D3 n, double r, double eps, double tie) {
  VertexResult v;
  for (const Segment& s : segs) {
    Crossing x = crossing(s, c, n, r, eps);
    if (x.margin < tie) ++v.ambiguous;
    if (x.hit) {
      ++v.hits;
      for (int k = 0; k < 3; ++k) v.sum[k] += s.w[k];
    }
  }
  return v;
}

}  // namespace tpde::oracle
