// A deliberately simple, independent oracle of the estimator's corrections (issue 42): every
// segment against one vertex's disc, in double precision, no buckets, no pre-test, no vector
// lanes, none of the kernel's functions. It restates, from their documented rules
// (kernels/estimate_vertex.h, host/estimate/disc_clip.h), what the product computes per crossing:
//  - the crossing test (the plain one of testkit/oracle.h, from either side for two-sided
//    vertices) with the concave correction (TP_CONCAVE_FIX): a segment whose first hit lies on the
//    vertex's own mesh also counts when it passes the disc's plane before its second hit t2, and
//    with TP_CONCAVE_NEAR only when that first hit lies within a quarter radius of the plane;
//  - the crease clip: a clipped side keeps the crossings that lie within the free radius of their
//    sector, the sector found from the crossing point's angle in the disc basis against the
//    sectors' boundary angles (TP_SECTORS steps of equal "diamond angle");
//  - the boundary correction (TP_BOUNDARY_FIX): the reachable part of the free region estimated
//    by Monte Carlo (points drawn uniformly in the whole disc or its free sectors, kept on the
//    positive side of the segment's origin plane), and the factor free area / reachable area
//    with tp_boundary_factor's documented rules: 1, uncounted, where the plane does not cut the
//    free region (within 1e-4 of parallel, or farther than its largest radius); 0, no crossing,
//    where the centre lies behind the plane by more than eps; else capped at
//    min(4, 16 area / (pi r^2));
//  - the sums of each side: w f, (w f)^2 and, on a clipped side, w f qu / r and w f qv / r.
// With each value, how far the product may lie from it:
//  - a crossing within rounding of flipping any condition (tie, plus the float rounding of the
//    heights and of the crossing point, evaluate's kFloatUlps) is `ambiguous`: left out of the
//    sums, its largest weight in `slack`;
//  - each Monte Carlo estimate's binomial variance (var_*), shared by the crossings of one origin
//    plane, so that their errors add coherently;
//  - the product's allowance (bias_*): for clipped sides its reachable area takes each sector along
//    its mid-line (tp_reachable_area), which sector_rule_bound bounds; and float rounding.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <tuple>
#include <vector>

#include <tpde/scene.h>

#include "disc_math.h"  // TP_SECTORS only: the number of sectors is part of the definition
#include "trace/segment.h"

namespace tpde::test::corr {

constexpr int kSectors = TP_SECTORS;

struct V3 {
  double x = 0, y = 0, z = 0;
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline double norm(V3 a) { return std::sqrt(dot(a, a)); }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline V3 v3(float3 a) { return {a.x, a.y, a.z}; }

// The disc basis (u, v) of unit n in which the sectors and moments are expressed: Duff et al.
// 2017's branchless basis, in double.
inline void basis(V3 n, V3& u, V3& v) {
  const double sign = n.z >= 0 ? 1.0 : -1.0, a = -1.0 / (sign + n.z), b = n.x * n.y * a;
  u = {1 + sign * n.x * n.x * a, sign * b, -sign * n.x};
  v = {b, sign + n.y * n.y * a, -n.y};
}

// The angle of the boundary between sectors k - 1 and k (k in 0 .. kSectors): each quadrant is cut
// into kSectors / 4 equal steps of the L1 arc of the unit diamond |x| + |y| = 1, so step t in
// [0, 1] of quadrant q is the direction (1 - t, t) turned by q right angles.
inline double boundary_angle(int k) {
  const double p = 4.0 * k / kSectors;
  const int q = std::min(3, int(std::floor(p)));
  const double t = p - q;
  return q * M_PI / 2 + std::atan2(t, 1 - t);
}
inline const std::array<double, kSectors + 1>& boundaries() {
  static const std::array<double, kSectors + 1> b = [] {
    std::array<double, kSectors + 1> out{};
    for (int k = 0; k <= kSectors; ++k) out[size_t(k)] = boundary_angle(k);
    return out;
  }();
  return b;
}
// The angle of (qu, qv) in [0, 2 pi), and the sector holding it.
inline double angle_of(double qu, double qv) {
  const double a = std::atan2(qv, qu);
  return a < 0 ? a + 2 * M_PI : a;
}
inline int sector_at(double angle) {
  const auto& b = boundaries();
  const int k = int(std::upper_bound(b.begin(), b.end(), angle) - b.begin()) - 1;
  return std::clamp(k, 0, kSectors - 1);
}

// One side's free region: the whole disc, or circular sectors of radius rho[k].
struct Side {
  bool clipped = false;
  std::array<double, kSectors> rho{};
  double area = 0;    // what the side's sum is divided by (the clips' area, given)
  double region = 0;  // the free region's own area: pi r^2, or the sum of its sectors'
  double rmax = 0;    // its largest radius
};
inline Side make_side(double r, const float* rho, double area) {
  Side s;
  s.area = area;
  s.clipped = rho != nullptr;
  if (!s.clipped) {
    s.region = M_PI * r * r, s.rmax = r;
    return s;
  }
  const auto& b = boundaries();
  for (int k = 0; k < kSectors; ++k) {
    s.rho[size_t(k)] = rho[k];
    s.region += 0.5 * s.rho[size_t(k)] * s.rho[size_t(k)] * (b[size_t(k) + 1] - b[size_t(k)]);
    s.rmax = std::max(s.rmax, s.rho[size_t(k)]);
  }
  return s;
}

struct Disc {
  V3 c, n, u, v;
  double r = 0, eps = 0;
  uint32_t mesh = 0;
  bool two_sided = false;
  Side side[2];  // front (along n), back
};
// The plane tolerance: the larger of 1e-3 r and 2^-17 times the centre's largest coordinate.
inline double plane_eps(double r, V3 c) {
  return std::max(1e-3 * r, std::ldexp(1.0, -17) * std::max({std::fabs(c.x), std::fabs(c.y), std::fabs(c.z)}));
}
inline Disc make_disc(float3 c, float3 n, float r, uint32_t mesh, bool two_sided) {
  Disc d;
  d.c = v3(c), d.n = v3(n);
  basis(d.n, d.u, d.v);
  d.r = r, d.eps = plane_eps(r, d.c), d.mesh = mesh, d.two_sided = two_sided;
  return d;
}

// Unit normals of the scene's triangles from their corners, in double (the origin planes).
inline std::vector<V3> origin_normals(const Scene& s) {
  std::vector<V3> out(s.triangles.size());
  for (size_t t = 0; t < out.size(); ++t) {
    const auto& tri = s.triangles[t];
    const V3 a = v3(s.positions[tri.v[0]]), b = v3(s.positions[tri.v[1]]), c = v3(s.positions[tri.v[2]]);
    const V3 m = cross(b - a, c - a);
    const double l = norm(m);
    out[t] = l > 0 ? m * (1 / l) : V3{};
  }
  return out;
}

struct Settings {
  bool concave = false, near = false, boundary = false;  // TP_CONCAVE_FIX, TP_CONCAVE_NEAR, TP_BOUNDARY_FIX
  int samples = 16384;                                   // Monte Carlo points per origin plane
  double tie = 0;  // distance (scene units) within which rounding may decide a condition
  uint64_t seed = 1;
};

struct SideResult {
  int hits = 0, ambiguous = 0;                 // crossings counted; crossings rounding may decide either way
  int corrected = 0, corrected_ambiguous = 0;  // crossings whose origin plane cuts the free region
  int mc_planes = 0, capped = 0;               // origin planes estimated; crossings at the factor's cap
  int concave_only = 0;                        // crossings only the concave correction admits
  int blocked_by_t2 = 0;                       // own-mesh crossings the concave rule refuses for their second hit
  int blocked_by_near = 0;  // ... for a first hit beyond a quarter radius of the plane (TP_CONCAVE_NEAR)
  std::array<double, 3> sum{}, sq{}, mu{}, mv{};                  // the oracle's sums (ambiguous crossings left out)
  std::array<double, 3> var_sum{}, var_sq{}, var_mu{}, var_mv{};  // their Monte Carlo variance
  std::array<double, 3> bias_sum{}, bias_sq{}, bias_mu{},
      bias_mv{};                              // the product's allowed offsets (sector rule, float)
  std::array<double, 3> slack{}, slack_sq{};  // the most the ambiguous crossings add to a sum, a square sum
  std::array<double, 3> mag{}, mag_sq{};      // sums of |terms|: float rounding scales with them
  std::array<double, 3> mom_round{};          // the moments' float rounding (the crossing point's)
  // w f times the direction the light came from (-d), per world axis: the --sh sums. Each term is
  // a sum's term times a unit vector's component, so the sum's tolerance bounds them.
  std::array<std::array<double, 3>, 3> dir{};
};
struct VertexResult {
  SideResult side[2];
};

// Three-valued decisions: a condition within its tie of flipping is unknown.
enum class T3 { F, T, U };
inline T3 less(double a, double b, double tie) { return a < b - tie ? T3::T : a > b + tie ? T3::F : T3::U; }
inline T3 both(T3 a, T3 b) { return a == T3::F || b == T3::F ? T3::F : a == T3::T && b == T3::T ? T3::T : T3::U; }
inline T3 either(T3 a, T3 b) { return a == T3::T || b == T3::T ? T3::T : a == T3::F && b == T3::F ? T3::F : T3::U; }
inline T3 negate(T3 a) { return a == T3::T ? T3::F : a == T3::F ? T3::T : T3::U; }

// Uniform doubles in [0, 1) from splitmix64.
struct Rng {
  uint64_t s;
  double next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return double((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }
};

// The fraction of `samples` points drawn uniformly in the side's free region (centre 0, in-plane
// coordinates along u and v) that lie on the positive side of the plane sc + x gu + y gv > 0.
inline double reachable_fraction(const Side& s, double r, double sc, double gu, double gv, int samples, Rng& g) {
  int in = 0;
  if (!s.clipped) {
    for (int i = 0; i < samples;) {
      const double x = 2 * g.next() - 1, y = 2 * g.next() - 1;
      if (x * x + y * y >= 1) continue;
      ++i;
      in += sc + r * (x * gu + y * gv) > 0;
    }
    return double(in) / samples;
  }
  const auto& b = boundaries();
  std::array<double, kSectors + 1> cdf{};
  for (int k = 0; k < kSectors; ++k)
    cdf[size_t(k) + 1] = cdf[size_t(k)] + s.rho[size_t(k)] * s.rho[size_t(k)] * (b[size_t(k) + 1] - b[size_t(k)]);
  for (int i = 0; i < samples; ++i) {
    const double pick = g.next() * cdf[kSectors];
    const int k = std::clamp(int(std::upper_bound(cdf.begin(), cdf.end(), pick) - cdf.begin()) - 1, 0, kSectors - 1);
    const double a = b[size_t(k)] + g.next() * (b[size_t(k) + 1] - b[size_t(k)]);
    const double rad = s.rho[size_t(k)] * std::sqrt(g.next());
    in += sc + rad * (std::cos(a) * gu + std::sin(a) * gv) > 0;
  }
  return double(in) / samples;
}

// How far the product's reachable area of a clipped side may lie from the true one, by its
// documented construction: each sector's part on the positive side of the plane is taken along
// the sector's mid-line, which lies inside the sector, so it is bounded by the parts along the
// directions of the sector where the plane's in-plane gradient G(a) = gu cos a + gv sin a is least
// and greatest (the part along a direction grows with G). The sum over sectors of that range;
// 0 for a whole disc (its part is the circular segment, in closed form).
inline double sector_rule_bound(const Side& s, double sc, double gu, double gv) {
  if (!s.clipped) return 0;
  const auto& b = boundaries();
  const double gl = std::hypot(gu, gv), ag = std::atan2(gv, gu);
  auto part = [&](double rho, double G) {  // the part along a direction of gradient G, times 2 / width
    double lo = 0, hi = rho;
    if (G > 0)
      lo = std::max(0.0, -sc / G);
    else if (G < 0)
      hi = std::min(rho, -sc / G);
    else if (!(sc > 0))
      hi = 0;
    return hi > lo ? hi * hi - lo * lo : 0.0;
  };
  auto holds = [](double a0, double a1, double a) {  // whether the wedge [a0, a1] holds angle a
    a = std::fmod(a - a0, 2 * M_PI);
    if (a < 0) a += 2 * M_PI;
    return a <= a1 - a0;
  };
  double bound = 0;
  for (int k = 0; k < kSectors; ++k) {
    const double a0 = b[size_t(k)], a1 = b[size_t(k) + 1], rho = s.rho[size_t(k)];
    double g0 = gu * std::cos(a0) + gv * std::sin(a0), g1 = gu * std::cos(a1) + gv * std::sin(a1);
    double gmin = std::min(g0, g1), gmax = std::max(g0, g1);
    if (holds(a0, a1, ag)) gmax = gl;
    if (holds(a0, a1, ag + M_PI)) gmin = -gl;
    bound += 0.5 * (part(rho, gmax) - part(rho, gmin)) * (a1 - a0);
  }
  return bound;
}

// A segment's origin plane seen from a disc: the centre's height sc over it (unit normal no,
// oriented along the segment), the length gl of no's part in the disc plane and its components
// gu, gv along the basis, and |oc| (the float rounding of sc grows with it).
struct Plane {
  double sc = 0, gl = 0, gu = 0, gv = 0, oc = 0;
};
inline Plane origin_plane(const Disc& D, V3 oc, V3 no) {
  Plane p;
  p.sc = -dot(oc, no);
  p.gl = norm(no - D.n * dot(no, D.n));
  p.gu = dot(no, D.u), p.gv = dot(no, D.v);
  p.oc = norm(oc);
  return p;
}
// Whether the plane cuts the side's free region by tp_boundary_factor's rule: not within 1e-4 of
// parallel, and nearer the centre than the region's largest radius.
// `tie` bounds the float rounding of sc (see kFloatUlps in evaluate).
inline T3 plane_cuts(const Side& S, const Plane& P, double tie) {
  const T3 tilted = less(1e-4, P.gl, 1e-7);
  if (tilted == T3::F) return T3::F;
  return both(tilted, less(P.sc / P.gl, S.rmax, tie / P.gl + 1e-6 * std::fabs(P.sc / P.gl)));
}
// Whether the centre lies behind the plane by more than eps: no light of the segment reaches it.
inline T3 centre_behind(const Plane& P, double eps, double tie) { return less(P.sc, -eps, tie); }
// The factor's cap: 4, and at most 16 times a whole disc's weight per crossing (16 area / (pi r^2)).
inline double factor_cap(const Side& S, double r) { return std::min(4.0, 16 * S.area / (M_PI * r * r)); }

// The boundary factor of a cutting plane by Monte Carlo, with its error and the product's allowance.
struct Factor {
  double f = 1, sigma = 0, bias = 0,
         p = 1;  // factor, its Monte Carlo error, the product's allowed offset, reached fraction
};
inline Factor factor_estimate(const Side& S, double r, const Plane& P, int samples, Rng& rng) {
  Factor x;
  const double cap = factor_cap(S, r);
  x.p = reachable_fraction(S, r, P.sc, P.gu, P.gv, samples, rng);
  const double a = S.region * x.p;  // the reachable area
  const double F = x.p > 0 ? S.area / a : INFINITY;
  x.f = std::min(cap, F);
  // Binomial error of p, through F = area / (region p): sigma_F = F sqrt((1 - p) / (M p)), and
  // min(cap, .) moves no more than its argument (nor beyond the cap).
  x.sigma = x.p > 0 ? std::min(cap, F * std::sqrt((1 - x.p) / (samples * x.p))) : cap;
  // The product's area may differ from a by its sector rule (sector_rule_bound) and by the float
  // rounding of the plane's distance sc / gl (a few ulps of |oc|, over gl) times the free region's
  // widest chord 2 rmax; its factor then lies between area / (a +- B), and within 1e-5 of that for
  // the float area itself (acos, the 64 sectors' float sum).
  const double B = sector_rule_bound(S, P.sc, P.gu, P.gv) + 2 * S.rmax * 1e-6 * (P.oc + std::fabs(P.sc)) / P.gl;
  const double lo = std::min(cap, S.area / (a + B)), hi = a > B ? std::min(cap, S.area / (a - B)) : cap;
  x.bias = std::max(x.f - lo, hi - x.f) + 1e-5 * x.f;
  return x;
}

// Every segment against vertex disc D (vertex index `id` seeds the Monte Carlo draws).
inline VertexResult evaluate(const Segments& segs, const std::vector<V3>& tri_n, const Disc& D, const Settings& st,
                             uint64_t id) {
  VertexResult out;
  // Monte Carlo groups: crossings of one side whose origin planes coincide (the same plane up to
  // rounding: one triangle, or coplanar ones) share one estimate, so their errors add coherently.
  struct Group {
    Factor x;
    // Over its crossings, per channel: the sums of w, w qu / r, w qv / r, |w qu / r|, |w qv / r|, w^2.
    std::array<double, 3> w{}, wu{}, wv{}, au{}, av{}, ww{};
  };
  std::map<std::tuple<int, long long, long long, long long, long long>, Group> groups;
  const double r = D.r, eps = D.eps, tie = st.tie;
  // The product's float rounding, bounded by kFloatUlps float epsilons of the magnitudes involved:
  // oc = o - c is off by up to that of |o| + |c|, the heights (oc.n) by that plus their own
  // products, the cosine d.n by a few ulps absolutely; the crossing distance t = so / -dns inherits
  // both divided by |dns| (a grazing segment's crossing point is ill-conditioned: 1e-3 r off for
  // one 4e-4 from parallel, measured), and q = oc + d t adds the rounding of oc and of d t.
  constexpr double kFloatUlps = 4 * 1.1920928955078125e-7;
  const double cmag = norm(D.c);
  for (size_t i = 0; i < segs.size(); ++i) {
    const Segment& s = segs[i];
    const V3 o{s.o[0], s.o[1], s.o[2]}, d{s.d[0], s.d[1], s.d[2]};
    const V3 oc = o - D.c;
    const double dn = dot(d, D.n);
    if (dn == 0) continue;
    const bool back = dn > 0;
    if (back && !D.two_sided) continue;
    // The side's view: heights along the side's normal (sg n), the segment running toward it.
    const double sg = back ? -1.0 : 1.0, dns = sg * dn, so = sg * dot(oc, D.n);
    const double mag = norm(o) + cmag + 3 * norm(oc), e_so = kFloatUlps * mag;
    const T3 above = less(eps, so, tie + e_so);  // the origin lies more than eps in front of the plane
    if (above == T3::F) continue;
    const double t = so / -dns;
    const V3 q = oc + d * t;
    const double e_q = (e_so + kFloatUlps * t) / std::fabs(dns) + kFloatUlps * (mag + t);
    const double dist = norm(q), tie_q = tie + e_q;
    const T3 inside = less(dist, r, tie_q);
    if (inside == T3::F) continue;
    // The heights of the first and second hits over the plane (their rounding: so's and t dns's).
    auto height_tie = [&](float th) { return tie + e_so + (th < 1e29f ? 2 * kFloatUlps * th : 0.0); };
    const double h1 = so + double(s.t1) * dns;
    const T3 plain = negate(less(eps, h1, height_tie(s.t1)));  // the first hit lies on or behind the plane
    T3 reach = plain;
    if (st.concave && s.hit_mesh == D.mesh) {
      const T3 near = st.near ? negate(less(0.25 * r, h1, height_tie(s.t1))) : T3::T;
      const T3 past = less(so + double(s.t2) * dns, -eps, height_tie(s.t2));  // the plane before the second hit
      if (plain == T3::F && above == T3::T && inside == T3::T) {
        out.side[back].blocked_by_t2 += near == T3::T && past == T3::F;
        out.side[back].blocked_by_near += near == T3::F && past == T3::T;
      }
      reach = either(reach, both(near, past));
    }
    T3 hit = both(above, both(inside, reach));
    if (hit == T3::F) continue;
    const int sd = back ? 1 : 0;
    const Side& S = D.side[sd];
    const double qu = dot(q, D.u), qv = dot(q, D.v);
    if (S.clipped) {
      const double a = angle_of(qu, qv);
      const int k = sector_at(a);
      T3 keep = less(dist, S.rho[size_t(k)], tie_q);
      const auto& b = boundaries();
      // Within rounding of a sector's edge the neighbour's radius may be the one read.
      if ((a - b[size_t(k)]) * dist < tie_q && less(dist, S.rho[size_t((k + kSectors - 1) % kSectors)], tie_q) != keep)
        keep = T3::U;
      if ((b[size_t(k) + 1] - a) * dist < tie_q && less(dist, S.rho[size_t((k + 1) % kSectors)], tie_q) != keep)
        keep = T3::U;
      hit = both(hit, keep);
      if (hit == T3::F) continue;
    }
    SideResult& R = out.side[sd];
    double fmax = 1;
    Group* grp = nullptr;
    bool uncertain = hit == T3::U;
    if (st.boundary && s.origin_tri != kNoTri) {
      V3 no = tri_n[s.origin_tri];
      const double nd = dot(no, d);
      if (std::fabs(nd) < 1e-6) uncertain = true;  // which way the plane faces is rounding's call
      if (nd < 0) no = no * -1.0;
      const Plane P = origin_plane(D, oc, no);
      fmax = std::max(1.0, factor_cap(S, r));
      const double e_sc = tie + kFloatUlps * mag;  // sc = -(oc.no), rounded as the heights
      const T3 cuts = plane_cuts(S, P, e_sc);
      if (cuts != T3::F) {
        const T3 behind = centre_behind(P, eps, e_sc);
        if (cuts == T3::U) {
          ++R.corrected_ambiguous;
          uncertain = true;
        } else if (hit == T3::U) {
          ++R.corrected_ambiguous;
        } else {
          ++R.corrected;
        }
        hit = both(hit, negate(both(cuts, behind)));
        if (hit == T3::F) continue;
        if (behind == T3::U) uncertain = true;
        const auto key = std::make_tuple(sd, std::llround(no.x * 1e6), std::llround(no.y * 1e6),
                                         std::llround(no.z * 1e6), std::llround(P.sc / std::max(tie, 1e-30)));
        auto [it, fresh] = groups.try_emplace(key);
        grp = &it->second;
        if (fresh) {
          Rng rng{st.seed * 0x9E3779B97F4A7C15ull ^ (id * 0xD1B54A32D192ED03ull) ^ (uint64_t(groups.size()) << 40)};
          grp->x = factor_estimate(S, r, P, st.samples, rng);
          ++R.mc_planes;
        }
      }
    }
    if (uncertain) {
      ++R.ambiguous;
      for (int c = 0; c < 3; ++c) {  // its largest term, and room for that term's float rounding
        R.slack[size_t(c)] += double(s.w[c]) * fmax * (1 + 1e-5);
        R.slack_sq[size_t(c)] += double(s.w[c]) * s.w[c] * fmax * fmax * (1 + 1e-5);
      }
      continue;
    }
    const double f = grp ? grp->x.f : 1.0;
    R.capped += grp && grp->x.f >= factor_cap(S, r);
    R.concave_only += plain == T3::F;
    ++R.hits;
    // The moments' terms w f q / r carry the crossing point's rounding over r (and the basis's).
    const double mom_round = (e_q + kFloatUlps * dist) / r;
    for (int c = 0; c < 3; ++c) {
      const double w = s.w[c], x = w * f;
      R.sum[size_t(c)] += x, R.sq[size_t(c)] += x * x;
      R.mag[size_t(c)] += std::fabs(x), R.mag_sq[size_t(c)] += x * x;
      for (int a = 0; a < 3; ++a) R.dir[size_t(a)][size_t(c)] -= x * double(s.d[a]);
      if (S.clipped) {
        R.mu[size_t(c)] += x * qu / r, R.mv[size_t(c)] += x * qv / r;
        R.mom_round[size_t(c)] += std::fabs(x) * mom_round;
      }
      if (grp) {
        grp->w[size_t(c)] += w, grp->ww[size_t(c)] += w * w;
        if (S.clipped) {
          grp->wu[size_t(c)] += w * qu / r, grp->wv[size_t(c)] += w * qv / r;
          grp->au[size_t(c)] += std::fabs(w * qu / r), grp->av[size_t(c)] += std::fabs(w * qv / r);
        }
      }
    }
  }
  for (const auto& [key, g] : groups) {
    SideResult& R = out.side[std::get<0>(key)];
    const double s2 = g.x.sigma * g.x.sigma, f = g.x.f, bias = g.x.bias;
    for (size_t c = 0; c < 3; ++c) {
      R.var_sum[c] += g.w[c] * g.w[c] * s2;
      R.var_sq[c] += 4 * f * f * g.ww[c] * g.ww[c] * s2;  // d(f^2) = 2 f df
      R.var_mu[c] += g.wu[c] * g.wu[c] * s2;
      R.var_mv[c] += g.wv[c] * g.wv[c] * s2;
      R.bias_sum[c] += g.w[c] * bias;
      R.bias_sq[c] += g.ww[c] * (2 * f + bias) * bias;
      R.bias_mu[c] += g.au[c] * bias;
      R.bias_mv[c] += g.av[c] * bias;
    }
  }
  return out;
}

// The local-linear fit's row (host/estimate/moment_fit.h) of a free region from its moments,
// computed by quadrature (5-point Gauss-Legendre in angle over each sector, the radial integrals
// in closed form) and Gaussian elimination, in units of r: the first row of M^-1, M = [A m^T; m S].
// The rules: no fit (zeros) for a region under a sixteenth of the disc, or whose variance factor
// A c0 exceeds 16.
inline std::array<double, 3> fit_row(const Side& s, double r) {
  static const double node[5] = {0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640, 0.9061798459386640};
  static const double weight[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665, 0.2369268850561891,
                                   0.2369268850561891};
  double M[3][3] = {};
  const auto& b = boundaries();
  for (int k = 0; k < kSectors; ++k) {
    const double rho = (s.clipped ? s.rho[size_t(k)] : r) / r, mid = 0.5 * (b[size_t(k)] + b[size_t(k) + 1]),
                 half = 0.5 * (b[size_t(k) + 1] - b[size_t(k)]);
    for (int j = 0; j < 5; ++j) {
      const double a = mid + half * node[j], h = half * weight[j], cu = std::cos(a), cv = std::sin(a);
      // Over the radius: the integrals of rho' d rho' (area), rho'^2 (first moments), rho'^3 (second).
      const double i1 = rho * rho / 2 * h, i2 = rho * rho * rho / 3 * h, i3 = rho * rho * rho * rho / 4 * h;
      const double f[3] = {1, cu, cv};
      for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q) M[p][q] += f[p] * f[q] * (p == 0 && q == 0 ? i1 : (p == 0 || q == 0) ? i2 : i3);
    }
  }
  const double A = M[0][0];
  // Solve M x = e0 (x is the first column of M^-1, which is symmetric: the first row).
  double a[3][4] = {{M[0][0], M[0][1], M[0][2], 1}, {M[1][0], M[1][1], M[1][2], 0}, {M[2][0], M[2][1], M[2][2], 0}};
  for (int p = 0; p < 3; ++p) {
    int piv = p;
    for (int q = p + 1; q < 3; ++q)
      if (std::fabs(a[q][p]) > std::fabs(a[piv][p])) piv = q;
    for (int j = 0; j < 4; ++j) std::swap(a[p][j], a[piv][j]);
    if (!(std::fabs(a[p][p]) > 1e-300)) return {0, 0, 0};
    for (int q = 0; q < 3; ++q) {
      if (q == p) continue;
      const double m = a[q][p] / a[p][p];
      for (int j = p; j < 4; ++j) a[q][j] -= m * a[p][j];
    }
  }
  const std::array<double, 3> row{a[0][3] / a[0][0], a[1][3] / a[1][1], a[2][3] / a[2][2]};
  if (!(A >= M_PI / 16) || !(row[0] * A <= 16)) return {0, 0, 0};
  return row;
}

}  // namespace tpde::test::corr
