/* The estimator's geometry, written once and compiled both as OpenCL C (kernels/estimate.cl)
 * and as C++ (the CPU path; kernels/tp_platform.h bridges the two): the Plücker pre-test against a triangle that
 * circumscribes the disc (paper 3.4.1), the exact front-side disc crossing test (paper 3), and the
 * direction-patch footprint of a disc (paper 3.5).
 *
 * All positions are relative to the scene centre. Tolerances, and why:
 *  - eps, the plane tolerance of a disc (tp_plane_tolerance): a segment counts when its origin
 *    lies more than eps in front of the disc plane and its first hit lies no more than eps in
 *    front. A photon that ends on the surface around the vertex ends on the plane up to rounding,
 *    so it counts; a photon that leaves that surface on its back side (a thin two-sided wall)
 *    starts within eps of the plane and does not. That rounding is a few ulps of the coordinates
 *    of points near the disc, so eps is the larger of 1e-3 r and 64 FLT_EPSILON times the
 *    vertex's largest coordinate. It is local on purpose: with the scene's radius in place of
 *    the vertex's coordinates, a 0.01-unit object over a 1e7-unit ground plane would get
 *    eps = 76 and read 0. With the default radius (up to 1.5e10 photons) the 1e-3 r term is the
 *    larger at every vertex, as |c| <= R; the other term matters for small discs far from the
 *    centre. A photon that comes from much farther away carries the rounding of its own,
 *    larger coordinates and may land up to that far off the plane: detail finer than about 1e-7
 *    of the coordinates involved cannot be resolved in float.
 *  - The Plücker triangle is widened by TP_PLUCKER_MARGIN so that rounding can never reject a
 *    crossing that the exact test accepts. The exact test's crossing point is off by up to a few
 *    ulps of |oc| / |d.n| (its distance along the ray over the cosine to the plane), so the
 *    pre-test decides only lines within TP_PLUCKER_MOST_RADII radii of the disc and at least
 *    TP_PLUCKER_LEAST_COS to its plane (there that error stays under a tenth of the margin), and
 *    passes the others to the exact test. */
#ifndef TPDE_DISC_MATH_H
#define TPDE_DISC_MATH_H

#ifndef TPDE_EMBEDDED
#include "tp_platform.h"
#endif

TP_NAMESPACE_BEGIN

#define TP_PLUCKER_MARGIN 1.015625f /* 1 + 2^-6 */
#define TP_PLUCKER_MOST_RADII 1024.0f
#define TP_PLUCKER_LEAST_COS 0.0625f
#define TP_PLANE_REL_TOL 7.62939453125e-6f /* 64 FLT_EPSILON = 2^-17 */

/* Explicit component arithmetic, so that OpenCL's built-in dot() (which may fuse or reorder)
 * never makes the two compilations round differently. */
TP_FN float tp_dot(float3 a, float3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
/* tp_dot on TP_LANES vectors at once, (ax, ay, az) . (bx, by, bz) lane by lane in tp_dot's order;
 * tp_dot8s against one vector b in every lane. */
TP_FN tp_f8 tp_dot8(tp_f8 ax, tp_f8 ay, tp_f8 az, tp_f8 bx, tp_f8 by, tp_f8 bz) { return ax * bx + ay * by + az * bz; }
TP_FN tp_f8 tp_dot8s(tp_f8 ax, tp_f8 ay, tp_f8 az, float3 b) {
  return tp_dot8(ax, ay, az, tp_splat8(b.x), tp_splat8(b.y), tp_splat8(b.z));
}
TP_FN float3 tp_sub(float3 a, float3 b) { return tp_make3(a.x - b.x, a.y - b.y, a.z - b.z); }
TP_FN float3 tp_add(float3 a, float3 b) { return tp_make3(a.x + b.x, a.y + b.y, a.z + b.z); }
TP_FN float3 tp_scale(float3 a, float s) { return tp_make3(a.x * s, a.y * s, a.z * s); }
TP_FN float3 tp_cross(float3 a, float3 b) {
  return tp_make3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}

/* An orthonormal basis (u, v) of the plane normal to unit n (Duff et al. 2017). */
TP_FN void tp_basis(float3 n, float3* u, float3* v) {
  float sign = n.z >= 0.0f ? 1.0f : -1.0f;
  float a = -1.0f / (sign + n.z);
  float b = n.x * n.y * a;
  *u = tp_make3(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
  *v = tp_make3(b, sign + n.y * n.y * a, -n.y);
}

/* A line in Plücker coordinates: direction d and moment m = p x d for any point p on it. */
typedef struct {
  float3 d;
  float3 m;
} TpLine;

TP_FN TpLine tp_line(float3 p, float3 d) {
  TpLine l;
  l.d = d;
  l.m = tp_cross(p, d);
  return l;
}

/* Permuted inner product: its sign says on which side line a passes line b. */
TP_FN float tp_side(TpLine a, TpLine b) { return tp_dot(a.d, b.m) + tp_dot(b.d, a.m); }

/* The three edges of the equilateral triangle circumscribing the disc (inradius r, slightly
 * widened), as lines in coordinates centred on the disc centre; and the disc's normal and radius. */
typedef struct {
  TpLine e[3];
  float3 n;
  float r;
} TpDiscTriangle;

TP_FN TpDiscTriangle tp_disc_triangle(float3 n, float r) {
  float3 u, v;
  tp_basis(n, &u, &v);
  const float R = 2.0f * r * TP_PLUCKER_MARGIN; /* circumradius = 2 x inradius */
  const float c = -0.5f, s = 0.86602540378f;    /* cos, sin of 120 degrees */
  float3 a0 = tp_scale(u, R);
  float3 a1 = tp_add(tp_scale(u, R * c), tp_scale(v, R * s));
  float3 a2 = tp_add(tp_scale(u, R * c), tp_scale(v, -R * s));
  TpDiscTriangle t;
  t.e[0] = tp_line(a0, tp_sub(a1, a0));
  t.e[1] = tp_line(a1, tp_sub(a2, a1));
  t.e[2] = tp_line(a2, tp_sub(a0, a2));
  t.n = n;
  t.r = r;
  return t;
}

/* Pre-test: may the line through oc (origin relative to the disc centre) along unit d cross the
 * disc? Yes where it passes through the circumscribing triangle, either way round (the exact test
 * decides the side), and for the lines it leaves to the exact test (see the top of this file). Its
 * moment is taken at the line's point nearest the centre, p = oc - d (oc.d), whose size is the
 * line's distance from the disc rather than the origin's. */
TP_FN int tp_plucker_pretest(const TpDiscTriangle* t, float3 oc, float3 d) {
  const float dn = tp_dot(d, t->n);
  const float far = tp_fabs(oc.x) + tp_fabs(oc.y) + tp_fabs(oc.z);
  if (!(tp_fabs(dn) >= TP_PLUCKER_LEAST_COS) || !(far <= TP_PLUCKER_MOST_RADII * t->r)) return 1;
  const float od = tp_dot(oc, d);
  TpLine l = tp_line(tp_sub(oc, tp_scale(d, od)), d);
  float s0 = tp_side(l, t->e[0]), s1 = tp_side(l, t->e[1]), s2 = tp_side(l, t->e[2]);
  return (s0 >= 0.0f && s1 >= 0.0f && s2 >= 0.0f) || (s0 <= 0.0f && s1 <= 0.0f && s2 <= 0.0f);
}

/* Exact test from one side: does the segment oc + t d, 0 <= t <= t_end, cross the disc (normal n,
 * radius^2 r2, centred at the origin of oc) from the side sgn * n points to (sgn = 1: the front,
 * -1: the back)? Multiplying by sgn = +-1 is exact, so the back test rounds exactly as the front
 * test with -n would. On a crossing, *q is the crossing point relative to the disc centre. */
TP_FN int tp_disc_crossing_side(float3 oc, float3 d, float t_end, float3 n, float sgn, float r2, float eps, float3* q) {
  float dn = sgn * tp_dot(d, n);
  if (!(dn < 0.0f)) return 0;
  float so = sgn * tp_dot(oc, n); /* height of the origin over the disc plane, on that side */
  if (!(so > eps)) return 0;
  if (so + t_end * dn > eps) return 0; /* the segment ends in front: no crossing */
  float t = so / -dn;
  *q = tp_add(oc, tp_scale(d, t));
  return tp_dot(*q, *q) < r2;
}

/* Exact test: does the segment oc + t d, 0 <= t <= t_end, cross the disc (normal n, radius^2 r2,
 * centred at the origin of oc) from its front side? On a crossing, *q is the crossing point
 * relative to the disc centre. */
TP_FN int tp_disc_crossing_at(float3 oc, float3 d, float t_end, float3 n, float r2, float eps, float3* q) {
  return tp_disc_crossing_side(oc, d, t_end, n, 1.0f, r2, eps, q);
}

/* The plane tolerance of a disc centred at c: the larger of eps_disc (1e-3 r) and the rounding
 * of coordinates as large as c's (see the top of this file). Max-abs, not a length: exact, and
 * the same in both compilations. */
TP_FN float tp_plane_tolerance(float eps_disc, float3 c) {
  float m = tp_fmax(tp_fabs(c.x), tp_fmax(tp_fabs(c.y), tp_fabs(c.z)));
  return tp_fmax(eps_disc, TP_PLANE_REL_TOL * m);
}

TP_FN int tp_disc_crossing(float3 oc, float3 d, float t_end, float3 n, float r2, float eps) {
  float3 q;
  return tp_disc_crossing_at(oc, d, t_end, n, r2, eps, &q);
}

/* Area of the part of a disc of radius r on the positive side of a line at signed distance
 * delta from its centre (delta > 0: the centre is on the kept side): a circular segment. */
TP_FN float tp_disc_part_area(float r, float delta) {
  if (delta >= r) return 3.14159265358979f * r * r;
  if (delta <= -r) return 0.0f;
  float x = delta / r;
  return r * r * (tp_acos(-x) + x * tp_sqrt(1.0f - x * x));
}

/* Sectors of a clipped disc (the crease correction): TP_SECTORS sectors of equal "diamond
 * angle", a pseudo-angle in [0, 4) computed with additions and one division only, so that both
 * compilations assign a point to the same sector. */
#define TP_SECTORS 64

TP_FN int tp_sector(float qu, float qv) {
  float a = tp_fabs(qu) + tp_fabs(qv);
  if (!(a > 0.0f)) return 0;
  float p;
  if (qv >= 0.0f)
    p = qu >= 0.0f ? qv / a : 1.0f - qu / a;
  else
    p = qu < 0.0f ? 2.0f - qv / a : 3.0f + qu / a;
  int k = (int)(p * (TP_SECTORS / 4.0f));
  return k < 0 ? 0 : (k > TP_SECTORS - 1 ? TP_SECTORS - 1 : k);
}

/* tp_sector on TP_LANES points at once, lane by lane the same float operations (each branch's
 * value is computed and the sign tests select one), for the lanes of `lanes`, which must hold
 * finite points (a crossing's lies within r of the centre); the others get 0, whatever their
 * coordinates hold. */
TP_FN tp_i8 tp_sector8(tp_f8 qu, tp_f8 qv, tp_i8 lanes) {
  const tp_f8 zero = tp_splat8(0.0f);
  const tp_f8 a = tp_fabs8(qu) + tp_fabs8(qv);
  const tp_f8 du = qu / a, dv = qv / a;
  const tp_f8 upper = tp_select8(tp_splat8(1.0f) - du, dv, qu >= zero);
  const tp_f8 lower = tp_select8(tp_splat8(3.0f) + du, tp_splat8(2.0f) - dv, qu < zero);
  tp_f8 p = tp_select8(lower, upper, qv >= zero);
  p = tp_select8(zero, p, lanes & (a > zero)); /* so p is in [0, 4]: no NaN reaches the conversion */
  const tp_i8 k = tp_trunc8(p * tp_splat8(TP_SECTORS / 4.0f));
  const tp_i8 lo = tp_selecti8(k, tp_splati8(0), k < tp_splati8(0));
  return tp_selecti8(lo, tp_splati8(TP_SECTORS - 1), lo > tp_splati8(TP_SECTORS - 1));
}

/* A direction patch (paper 3.5): rays whose directions lie within angle theta of the patch's
 * representative direction D are binned by where their line meets a plane normal to D, in 2D
 * coordinates (x U, x V), on a uniform grid. Each direction patch is cut into depth slabs along D
 * (beyond the paper): the sub-patch of slab j serves the discs whose centres lie at depths
 * [lo, hi) and bins every segment that can reach such a disc at the plane in the middle of the
 * slab, so the widening grows with the slab's half-thickness instead of the scene's radius. The
 * cells may be taller (along V) than wide: fewer, fuller rows where rays are sparse
 * (host/estimate/frames.cpp). */
typedef struct {
  float4 D;  /* xyz: representative direction; w: tan(theta) */
  float4 U;  /* xyz: first in-plane axis; w: grid origin along U */
  float4 V;  /* xyz: second in-plane axis; w: grid origin along V */
  float4 G;  /* x: 1 / cell size along U; y: sin(theta); z: 1 / cell size along V; w unused */
  float4 Z;  /* x: depth of the binning plane along D; y, z: the slab [lo, hi) of disc depths */
  int4 grid; /* x: cells along U; y: cells along V; z: index of the patch's first cell */
} TpPatch;

/* Grid coordinates of a ray's line in a patch. */
TP_FN void tp_patch_point(const TpPatch* p, float3 o, float3 d, float* u, float* v) {
  float3 D = tp_make3(p->D.x, p->D.y, p->D.z);
  float s = (p->Z.x - tp_dot(o, D)) / tp_dot(d, D);
  float3 q = tp_add(o, tp_scale(d, s));
  *u = (tp_dot(q, tp_make3(p->U.x, p->U.y, p->U.z)) - p->U.w) * p->G.x;
  *v = (tp_dot(q, tp_make3(p->V.x, p->V.y, p->V.z)) - p->V.w) * p->G.z;
}

/* An upper bound of sqrt(1 - x^2) (the sine of the angle whose cosine is x) for |x| <= 1 + 1e-6,
 * with room for the rounding of unit vectors (|n|^2 within 1e-6 of 1): 1 - x^2 / 2 >= sqrt(1 - x^2),
 * and the 1e-6 covers sqrt(1 - x^2 + 1e-6). No square root: the pairing and the estimator call it
 * for every disc and patch. */
TP_FN float tp_sine_bound(float x) { return 1.0f - 0.5f * x * x + 1e-6f; }

/* The half-widths, along a patch's axes U and V (unit, normal to D and to each other), of the
 * region where a ray that crosses a disc (normal n, radius r) with direction within theta of D
 * (tan_theta) meets a plane normal to D at depth distance `gap` from the disc's centre, around the
 * centre's projection. A disc point c + a (a normal to n, |a| <= r) projects along D to U.a within
 * r sqrt(1 - (n.U)^2) of the centre's, and lies at most r sqrt(1 - (n.D)^2) deeper or shallower; a
 * ray within theta of D moves tan(theta) sideways per unit of depth. So the half-width along U is
 * r sqrt(1 - (n.U)^2) + (gap + r sqrt(1 - (n.D)^2)) tan(theta), likewise along V, with the sines
 * bounded by tp_sine_bound and a margin for the float rounding of the projections. Separate
 * half-widths because a disc seen edge-on along U covers a slit, not a square, so its footprint
 * holds fewer candidates. */
TP_FN void tp_footprint_radii(float3 D, float3 U, float3 V, float tan_theta, float gap, float3 n, float r, float* ru,
                              float* rv) {
  const float h = gap + r * tp_sine_bound(tp_dot(n, D));
  const float spread = h * tan_theta, margin = 1e-6f * (h + r);
  *ru = (r * tp_sine_bound(tp_dot(n, U)) + spread) * 1.0001f + margin;
  *rv = (r * tp_sine_bound(tp_dot(n, V)) + spread) * 1.0001f + margin;
}

/* Whether every direction of patch p leaves the front of a disc with normal n (d.n >= 0 for all
 * directions within theta of D), so that none can cross it. A two-sided disc is never skipped for
 * its orientation: directions that cannot cross its front cross its back. The same test for every
 * sub-patch of a direction patch (they share D and theta). */
TP_FN int tp_patch_faces_away(TP_GLOBAL const TpPatch* p, float3 n, int two_sided) {
  return !two_sided && tp_dot(tp_make3(p->D.x, p->D.y, p->D.z), n) > p->G.y * 1.0001f + 1e-6f;
}

/* Whether sub-patch p's slab [lo, hi) holds depth cd (a disc centre's, along D). */
TP_FN int tp_slab_holds(TP_GLOBAL const TpPatch* p, float cd) { return cd >= p->Z.y && cd < p->Z.z; }

/* The slab (0 .. slabs - 1) whose sub-patch serves a disc centred at depth cd along D, among a
 * direction patch's sub-patches first[0 .. slabs - 1]; slabs when none does (the disc lies outside
 * every slab). Slabs partition depth, so at most one does: the one tp_patch_cells accepts. */
TP_FN int tp_serving_slab(TP_GLOBAL const TpPatch* first, int slabs, float cd) {
  int j = 0;
  while (j < slabs && !tp_slab_holds(&first[j], cd)) ++j;
  return j;
}

/* The cells a disc (centre c, normal n, radius r) can receive rays from in a patch, as an
 * inclusive range; returns 0 when no ray of the patch can cross the disc from its front (nor, for
 * a two-sided disc, from its back), or when the disc belongs to another slab. A ray meeting the disc at x (|x - c| <=
 * r) with direction within theta of D meets the binning plane (depth z) within tp_footprint_radii of c's projection:
 * that widened footprint is covered. */
TP_FN int tp_patch_cells(TP_GLOBAL const TpPatch* p, float3 c, float3 n, int two_sided, float r, int* u0, int* u1,
                         int* v0, int* v1) {
  float3 D = tp_make3(p->D.x, p->D.y, p->D.z);
  if (tp_patch_faces_away(p, n, two_sided)) return 0;
  const float cd = tp_dot(c, D);
  if (!tp_slab_holds(p, cd)) return 0; /* slabs partition depth: one sub-patch per disc */
  const float3 U = tp_make3(p->U.x, p->U.y, p->U.z), V = tp_make3(p->V.x, p->V.y, p->V.z);
  float ru, rv;
  tp_footprint_radii(D, U, V, p->D.w, tp_fabs(cd - p->Z.x), n, r, &ru, &rv);
  float cu = (tp_dot(c, U) - p->U.w) * p->G.x;
  float cv = (tp_dot(c, V) - p->V.w) * p->G.z;
  float wu = ru * p->G.x, wv = rv * p->G.z;
  float fu0 = tp_floor(cu - wu), fu1 = tp_floor(cu + wu), fv0 = tp_floor(cv - wv), fv1 = tp_floor(cv + wv);
  int nu = p->grid.x, nv = p->grid.y;
  if (fu1 < 0.0f || fv1 < 0.0f || fu0 > (float)(nu - 1) || fv0 > (float)(nv - 1)) return 0;
  *u0 = fu0 < 0.0f ? 0 : (int)fu0;
  *v0 = fv0 < 0.0f ? 0 : (int)fv0;
  *u1 = fu1 > (float)(nu - 1) ? nu - 1 : (int)fu1;
  *v1 = fv1 > (float)(nv - 1) ? nv - 1 : (int)fv1;
  return 1;
}

/* The cell a binned point falls in. Points are clamped onto the grid (the grid covers all rays of
 * its patch, so this only absorbs rounding); the float clamp comes first so that no cast overflows. */
TP_FN int tp_cell_index(const TpPatch* p, float u, float v) {
  float fu = tp_floor(u), fv = tp_floor(v);
  float mu = (float)(p->grid.x - 1), mv = (float)(p->grid.y - 1);
  fu = fu >= 0.0f ? (fu <= mu ? fu : mu) : 0.0f; /* NaN goes to 0 */
  fv = fv >= 0.0f ? (fv <= mv ? fv : mv) : 0.0f;
  return p->grid.z + (int)fv * p->grid.x + (int)fu;
}

TP_NAMESPACE_END
#endif
