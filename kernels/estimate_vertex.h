/* The per-vertex estimator: the sum of the weights of the segments that cross a vertex's disc from
 * its front side (paper 3), over the ray buckets its tile was paired with. The same functions run
 * in a TBB loop on the CPU (host/estimator_cpu.cpp) and in the OpenCL kernel (kernels/estimate.cl).
 * Every vertex is owned by one work item and visits its entries and rays in a fixed order, so the
 * sums need no atomics and do not depend on scheduling. Both back ends walk a tile's vertices
 * entry by entry, so that the rays of an entry are loaded once and reused from cache by the
 * whole tile. */
#ifndef TPDE_ESTIMATE_VERTEX_H
#define TPDE_ESTIMATE_VERTEX_H
#ifndef TPDE_EMBEDDED
#include "disc_math.h"
#endif

TP_NAMESPACE_BEGIN

/* Compensated (Kahan) float accumulation: three channels of a vertex's sum. */
typedef struct {
  float s[3];
  float c[3];
} TpSum;

TP_FN void tp_sum_add(TpSum* a, int k, float x) {
  float y = x - a->c[k];
  float t = a->s[k] + y;
  a->c[k] = (t - a->s[k]) - y;
  a->s[k] = t;
}

/* Corrections and switches, as bits of TpEstimateParams.flags. */
#define TP_CONCAVE_FIX 1u  /* paper 3.6.1: same-mesh first hits count up to the second hit */
#define TP_BOUNDARY_FIX 2u /* paper 3.6.2: divide by the part of the disc the origin can reach */
#define TP_PLUCKER 4u      /* run the Plücker pre-test before the exact disc test */
#define TP_CONCAVE_NEAR 8u /* with TP_CONCAVE_FIX: only past own-mesh hits near the disc's plane */
#define TP_DIRECTIONS 16u  /* also sum each crossing's weight times its incident direction (L1 SH) */
#define TP_NO_CLIP 0xFFFFFFFFu
#define TP_NO_TRI 0xFFFFFFFFu /* origin of a segment from a distant light: no origin plane */

/* The estimator's scalar settings: passed by value to the kernel and by pointer to the shared
 * functions. Its layout is part of the host/device ABI: tp_abi_layout() lists it, and the host
 * compares its own list with the device's before the first launch (host/estimate/estimator_cl.cpp). */
typedef struct {
  uint flags;        /* TP_CONCAVE_FIX | TP_BOUNDARY_FIX | TP_PLUCKER */
  uint channels;     /* power floats per ray: 3 (RGB) or 1 (grey scenes) */
  uint vertex_count; /* vertices in tile order; the last tile may be partial */
  uint tile_size;    /* vertices per tile = work-group size */
  uint groups;       /* light groups whose sums are kept apart (TpRays::group; 0: none) */
  uint pad1, pad2, pad3;
} TpEstimateParams;

/* The bucketed rays of a pass (host/estimate/buckets.h), as structure-of-arrays so that the
 * exact test runs on TP_LANES rays at once: origin (ox, oy, oz), unit direction (dx, dy, dz), the
 * distances to the first hit (t1) and to the second surface along the line (t2), the first-hit
 * mesh, the scene triangle the segment leaves (its plane is the boundary correction's origin
 * plane; tri_n holds every triangle's unit normal), and `channels` floats of power per ray. The
 * per-ray arrays hold TP_LANES padding entries past the last ray, so a vector load never reads
 * outside them. */
typedef struct {
  TP_GLOBAL const TpPatch* patches;
  TP_GLOBAL const uint* cell_start;
  TP_GLOBAL const float* ox;
  TP_GLOBAL const float* oy;
  TP_GLOBAL const float* oz;
  TP_GLOBAL const float* dx;
  TP_GLOBAL const float* dy;
  TP_GLOBAL const float* dz;
  TP_GLOBAL const float* t1;
  TP_GLOBAL const float* t2;
  TP_GLOBAL const uint* mesh;
  TP_GLOBAL const uint* origin;
  TP_GLOBAL const float4* tri_n;
  TP_GLOBAL const float* w;
  TP_GLOBAL const uint* group; /* each ray's light group, read only when TpEstimateParams::groups > 0 */
} TpRays;

/* The free regions of clipped discs (host/estimate/disc_clip.h): TP_SECTORS radii per clipped
 * vertex, and the sectors' mid-lines and widths. */
typedef struct {
  TP_GLOBAL const float* radii;
  TP_GLOBAL const float4* dir;
} TpSectors;

/* Where tp_vertex_end writes a vertex's results (indexed by tile-order position). */
typedef struct {
  TP_GLOBAL float4* sum; /* front */
  TP_GLOBAL float4* sum_back;
  /* The first moments of a clipped side's sum, per channel: the power times the crossing point's
   * coordinates along the disc basis (u, v), in units of r (zero for a whole disc). */
  TP_GLOBAL float4* mom_u; /* front */
  TP_GLOBAL float4* mom_v;
  TP_GLOBAL float4* mom_u_back;
  TP_GLOBAL float4* mom_v_back;
  TP_GLOBAL float4* sq; /* front: the sum of the squared weights, for the standard error */
  TP_GLOBAL float4* sq_back;
  TP_GLOBAL uint* hits; /* front */
  TP_GLOBAL uint* hits_back;
  TP_GLOBAL uint* cand;
  TP_GLOBAL uint* corrected; /* both sides */
  /* With TP_DIRECTIONS: per vertex six float4, the front's then the back's sums of the weight times
   * the incident direction's world x, y and z (channels in x, y, z), at 6 v + 3 side + axis. */
  TP_GLOBAL float4* dir;
  /* With light groups (G = TpEstimateParams::groups > 0): per vertex, group and side (front 0,
   * back 1), at (v G + g) 2 + side, the crossings (ghits) and TP_GROUP_FLOATS floats (gsum): the
   * compensated sums of w f (4 sums, then 4 compensations, by channel) and of (w f)^2 (the same). */
  TP_GLOBAL float* gsum;
  TP_GLOBAL uint* ghits;
} TpOutputs;
#define TP_GROUP_FLOATS 16u

/* The ABI check: sizes and field offsets of the structs that cross from host to device, in a
 * fixed order. Both compilations run this same function; the lists must be equal. */
#define TP_ABI_WORDS 16
TP_FN void tp_abi_layout(uint* out) {
  TpEstimateParams p;
  TpPatch q;
  out[0] = (uint)sizeof(TpEstimateParams);
  out[1] = (uint)((char*)&p.flags - (char*)&p);
  out[2] = (uint)((char*)&p.channels - (char*)&p);
  out[3] = (uint)((char*)&p.vertex_count - (char*)&p);
  out[4] = (uint)((char*)&p.tile_size - (char*)&p);
  out[5] = (uint)((char*)&p.groups - (char*)&p);
  out[6] = (uint)sizeof(TpPatch);
  out[7] = (uint)((char*)&q.U - (char*)&q);
  out[8] = (uint)((char*)&q.V - (char*)&q);
  out[9] = (uint)((char*)&q.G - (char*)&q);
  out[10] = (uint)((char*)&q.Z - (char*)&q);
  out[11] = (uint)((char*)&q.grid - (char*)&q);
  out[12] = (uint)sizeof(float4);
  out[13] = (uint)sizeof(uint4);
  out[14] = (uint)sizeof(int4);
  out[15] = 0x7064u; /* "tp": a marker, so an unwritten buffer never passes */
}

/* Per-vertex inputs beyond position and normal: the disc's radius (Tiles::vrad; one per vertex,
 * chosen by the host: host/solve/vertex_radius.h), and (Tiles::vside) the free regions of both
 * sides and whether the back is estimated. x: offset of the front's TP_SECTORS free radii in the sector
 * table, or TP_NO_CLIP for a whole disc; y: the same for the back; z: the back's free area (float
 * bits); w: TP_TWO_SIDED when crossings from the back are counted. vnrm.w holds the front's area. */
#define TP_TWO_SIDED 1u

/* One side of a vertex's disc: its free region and its sums: of the crossings' weights w f (power
 * times the boundary correction's factor) and of their squares (w f)^2, from which the host makes
 * the standard error (host/solve/solve.cpp). A clipped side also sums w f times the crossing point
 * (qu, qv, in the disc basis, in units of r): the first moments that the local-linear fit of the
 * host (host/estimate/moment_fit.h) needs. */
typedef struct {
  TpSum sum, sq, mu, mv;
  TpSum dir[3]; /* with TP_DIRECTIONS: w f times the incident direction -d, world x, y, z */
  uint hits, corrected, clip;
  float area, rmax;
} TpSide;

/* One sample vertex's running state: its disc (centre, normal, basis, radius), and its front (along
 * n) and back sides. vpos.w carries the vertex's mesh id (bits). */
typedef struct {
  float3 c, n, u, v;
  TpSide front, back;
  /* With light groups: this vertex's blocks of TpOutputs::gsum and ghits (each crossing adds to its
   * group's there: the vertex is its work item's alone), and the number of groups (0: none). */
  TP_GLOBAL float* gsum;
  TP_GLOBAL uint* ghits;
  uint groups;
  uint cand, mesh, two_sided;
  float r;   /* this disc's radius */
  float eps; /* this disc's plane tolerance: 1e-3 r, or the rounding of its coordinates if larger */
} TpVertexState;

TP_FN void tp_side_begin(TpSide* d, uint clip, float area, float r, const TpSectors* sec) {
  for (int k = 0; k < 3; ++k) {
    d->sum.s[k] = 0.0f;
    d->sum.c[k] = 0.0f;
    d->mu.s[k] = 0.0f;
    d->mu.c[k] = 0.0f;
    d->mv.s[k] = 0.0f;
    d->mv.c[k] = 0.0f;
    d->sq.s[k] = 0.0f;
    d->sq.c[k] = 0.0f;
    for (int a = 0; a < 3; ++a) {
      d->dir[a].s[k] = 0.0f;
      d->dir[a].c[k] = 0.0f;
    }
  }
  d->hits = 0;
  d->corrected = 0;
  d->clip = clip;
  d->area = area;
  d->rmax = r;
  if (clip != TP_NO_CLIP) {
    float m = 0.0f;
    for (int k = 0; k < TP_SECTORS; ++k) m = tp_fmax(m, sec->radii[clip + (uint)k]);
    d->rmax = m;
  }
}

TP_FN void tp_vertex_begin(TpVertexState* s, float4 pos, float4 nrm, uint4 side, float r, const TpSectors* sec) {
  s->c = tp_make3(pos.x, pos.y, pos.z);
  s->n = tp_make3(nrm.x, nrm.y, nrm.z);
  tp_basis(s->n, &s->u, &s->v);
  s->cand = 0;
  s->mesh = tp_as_uint(pos.w);
  s->two_sided = (side.w & TP_TWO_SIDED) != 0u;
  s->r = r;
  s->eps = tp_plane_tolerance(1e-3f * r, s->c);
  tp_side_begin(&s->front, side.x, nrm.w, r, sec);
  tp_side_begin(&s->back, s->two_sided ? side.y : TP_NO_CLIP, tp_as_float(side.z), r, sec);
  s->gsum = 0;
  s->ghits = 0;
  s->groups = 0;
}

/* With `groups` light groups: points the state at vertex v's blocks of the group sums and clears
 * them (a launch's outputs start at zero). */
TP_FN void tp_vertex_groups(TpVertexState* s, uint v, uint groups, const TpOutputs* out) {
  s->groups = groups;
  if (!groups) return;
  s->gsum = out->gsum + (size_t)v * groups * 2u * TP_GROUP_FLOATS;
  s->ghits = out->ghits + (size_t)v * groups * 2u;
  for (uint k = 0; k < groups * 2u * TP_GROUP_FLOATS; ++k) s->gsum[k] = 0.0f;
  for (uint k = 0; k < groups * 2u; ++k) s->ghits[k] = 0u;
}

/* Compensated (Kahan) float accumulation into memory: sum at a, compensation at c. */
TP_FN_INLINE void tp_sum_add_at(TP_GLOBAL float* a, TP_GLOBAL float* c, float x) {
  const float y = x - *c;
  const float t = *a + y;
  *c = (t - *a) - y;
  *a = t;
}

/* One crossing of ray i (its power times f) on side `back` of the state's vertex, added to its
 * light group's sums. */
TP_FN_INLINE void tp_group_add(TpVertexState* s, uint back, float f, uint i, const TpRays* rays, uint channels) {
  const uint at = rays->group[i] * 2u + back;
  TP_GLOBAL float* q = s->gsum + (size_t)at * TP_GROUP_FLOATS;
  for (uint k = 0; k < channels; ++k) {
    const float x = rays->w[i * channels + k] * f;
    tp_sum_add_at(q + k, q + 4u + k, x);
    tp_sum_add_at(q + 8u + k, q + 12u + k, x * x);
  }
  ++s->ghits[at];
}

/* The area of a side's free region (clip, rmax; u, v the disc basis, n its normal) on the positive
 * side of the origin plane of a segment (unit normal no, oriented along the segment), for the
 * boundary correction; -1 when the plane does not cut the free region (it is parallel to the
 * disc, or passes farther than the free region's largest radius from the centre, or there is
 * none: a segment from a distant light has a zero origin normal): the segment then takes the
 * plain disc area, with no area computed. The free regions of both sides lie in the same plane,
 * so the geometry is the same for both; only the region differs. */
TP_FN float tp_reachable_area(float3 n, float3 u, float3 v, uint clip, float rmax, float3 oc, float3 no, float r,
                              const TpSectors* sec) {
  const float sc = -tp_dot(oc, no); /* height of the disc centre over the origin plane */
  const float nn = tp_dot(no, n);
  const float3 g = tp_sub(no, tp_scale(n, nn));
  const float gl = tp_sqrt(tp_dot(g, g));
  if (!(gl > 1e-4f)) return -1.0f; /* planes (nearly) parallel: the plane does not cut the disc */
  const float delta = sc / gl;
  if (delta >= rmax) return -1.0f;
  if (clip == TP_NO_CLIP) return tp_disc_part_area(r, delta);
  float area = 0.0f;
  for (int k = 0; k < TP_SECTORS; ++k) {
    const float4 sd = sec->dir[k];
    const float rho = sec->radii[clip + (uint)k];
    const float a = tp_dot(tp_add(tp_scale(u, sd.x), tp_scale(v, sd.y)), no);
    float lo = 0.0f, hi = rho;
    if (a > 0.0f) {
      lo = tp_fmax(0.0f, -sc / a);
    } else if (a < 0.0f) {
      float t = -sc / a;
      hi = t < hi ? t : hi;
    } else if (!(sc > 0.0f)) {
      hi = 0.0f;
    }
    if (hi > lo) area += 0.5f * (hi * hi - lo * lo) * sd.z;
  }
  return area;
}

/* One crossing, on one side: its power times f (the boundary correction's factor, 1 without it)
 * and, on a clipped side, that times the crossing point's coordinates qu / r and qv / r; with
 * `directions`, that times the direction the light arrives from (-d, world axes). */
TP_FN_INLINE void tp_side_add(TpSide* d, float f, float qu, float qv, uint i, float r, const TpRays* rays,
                              uint channels, int directions) {
  for (uint k = 0; k < channels; ++k) {
    const float x = rays->w[i * channels + k] * f;
    tp_sum_add(&d->sum, (int)k, x);
    tp_sum_add(&d->sq, (int)k, x * x);
  }
  if (d->clip != TP_NO_CLIP) {
    const float su = qu / r, sv = qv / r;
    for (uint k = 0; k < channels; ++k) {
      const float wf = rays->w[i * channels + k] * f;
      tp_sum_add(&d->mu, (int)k, wf * su);
      tp_sum_add(&d->mv, (int)k, wf * sv);
    }
  }
  if (directions) {
    const float w3[3] = {-rays->dx[i], -rays->dy[i], -rays->dz[i]};
    for (uint k = 0; k < channels; ++k) {
      const float wf = rays->w[i * channels + k] * f;
      for (int a = 0; a < 3; ++a) tp_sum_add(&d->dir[a], (int)k, wf * w3[a]);
    }
  }
  ++d->hits;
}

/* The exact test on TP_LANES rays at once, rays i .. i + TP_LANES - 1 (those before `last`): the
 * lanes whose segment crosses the disc (centre c, normal n) from the side it comes from, the back
 * only for a two-sided vertex, as bits (bit k: ray i + k). Lane by lane these are exactly the float
 * operations, in the same order, of the side test tp_disc_crossing_side with sgn = -1 for rays
 * running along n; so the vector and scalar forms, and the two compilations, decide every ray
 * alike. With the concave correction a segment whose first hit is on the vertex's own mesh, near
 * the plane, also counts when it passes the plane before its second hit. For the crossings: the crossing point q and
 * the origin oc relative to c, and which of them come from the back (bits). */
typedef struct {
  tp_f8 qx, qy, qz, ocx, ocy, ocz;
  uint back;
} TpCrossings8;

TP_FN uint tp_screen8(const TpRays* rays, uint i, uint last, float3 c, float3 n, uint mesh, int two_sided, int concave,
                      float r2, float eps, TpCrossings8* x) {
  const tp_f8 dx = tp_load8(rays->dx, i), dy = tp_load8(rays->dy, i), dz = tp_load8(rays->dz, i);
  const tp_f8 dn = tp_dot8s(dx, dy, dz, n);
  const tp_i8 from_back = dn > tp_splat8(0.0f);
  const tp_f8 sgn = tp_select8(tp_splat8(1.0f), tp_splat8(-1.0f), from_back);
  const tp_f8 ocx = tp_load8(rays->ox, i) - tp_splat8(c.x);
  const tp_f8 ocy = tp_load8(rays->oy, i) - tp_splat8(c.y);
  const tp_f8 ocz = tp_load8(rays->oz, i) - tp_splat8(c.z);
  const tp_f8 dns = sgn * dn;
  const tp_f8 so = sgn * tp_dot8s(ocx, ocy, ocz, n);
  const tp_f8 veps = tp_splat8(eps);
  const tp_f8 h1 = so + tp_load8(rays->t1, i) * dns; /* the first hit's height over the plane */
  tp_i8 reach = ~(h1 > veps);
  /* Past a first hit on the vertex's own mesh (the concave correction), a segment counts when it
   * passes the disc's plane before its second hit and, with the crease correction (concave == 2:
   * the crease clips handle edges and corners), when that hit lies within a quarter radius of
   * the plane (a concave fold near the vertex: inside a sphere of radius R it is r^2 / 2R).
   * Others reached the disc's surface from behind, through the inside of a closed mesh (a roof
   * slab's top, then its bottom: Sponza's roof read the sun underneath). */
  if (concave) {
    const float h_near = concave == 2 ? 0.25f * tp_sqrt(r2) : 3.0e38f;
    reach = reach | ((tp_loadu8(rays->mesh, i) == tp_splatu8(mesh)) & ~(h1 > tp_splat8(h_near)) &
                     (so + tp_load8(rays->t2, i) * dns < -veps));
  }
  tp_i8 m = (dns < tp_splat8(0.0f)) & (so > veps) & reach;
  if (!two_sided) m = m & ~from_back;
  m = m & (tp_iota8() < tp_splati8((int)(last - i)));
  const tp_f8 t = so / -dns;
  const tp_f8 qx = ocx + dx * t, qy = ocy + dy * t, qz = ocz + dz * t;
  m = m & (qx * qx + qy * qy + qz * qz < tp_splat8(r2));
  const uint bits = tp_bits8(m);
  /* x is written only for a screen that crosses (one in ~25 on the room): written always, the
   * stores cost PoCL's loop 6 of them per screen. */
  if (bits) {
    x->qx = qx, x->qy = qy, x->qz = qz;
    x->ocx = ocx, x->ocy = ocy, x->ocz = ocz;
    x->back = tp_bits8(from_back);
  }
  return bits;
}

/* The Plücker pre-test (paper 3.4.1; tp_plucker_pretest in disc_math.h) on TP_LANES rays at once,
 * rays i .. i + TP_LANES - 1 (those before `last`): the lanes that may cross the disc centred at c
 * (through the widened triangle around it, or undecided), as bits. Lane by lane these are
 * tp_plucker_pretest's float operations in its order, so the vector and scalar forms decide alike;
 * a screen whose lanes all fail is skipped, with the same sums. */
TP_FN uint tp_plucker8(const TpRays* rays, uint i, uint last, float3 c, const TpDiscTriangle* t) {
  const tp_f8 dx = tp_load8(rays->dx, i), dy = tp_load8(rays->dy, i), dz = tp_load8(rays->dz, i);
  const tp_f8 ocx = tp_load8(rays->ox, i) - tp_splat8(c.x);
  const tp_f8 ocy = tp_load8(rays->oy, i) - tp_splat8(c.y);
  const tp_f8 ocz = tp_load8(rays->oz, i) - tp_splat8(c.z);
  const tp_f8 dn = tp_dot8s(dx, dy, dz, t->n);
  const tp_f8 far = tp_fabs8(ocx) + tp_fabs8(ocy) + tp_fabs8(ocz);
  const tp_i8 undecided =
      ~(tp_fabs8(dn) >= tp_splat8(TP_PLUCKER_LEAST_COS)) | ~(far <= tp_splat8(TP_PLUCKER_MOST_RADII * t->r));
  const tp_f8 od = tp_dot8(ocx, ocy, ocz, dx, dy, dz);
  const tp_f8 px = ocx - dx * od, py = ocy - dy * od, pz = ocz - dz * od;
  /* The line's moment p x d (tp_cross). */
  const tp_f8 mx = py * dz - pz * dy, my = pz * dx - px * dz, mz = px * dy - py * dx;
  tp_i8 pos = tp_splati8(-1), neg = tp_splati8(-1);
  for (int k = 0; k < 3; ++k) {
    const tp_f8 side = tp_dot8s(dx, dy, dz, t->e[k].m) + tp_dot8s(mx, my, mz, t->e[k].d);
    pos = pos & (side >= tp_splat8(0.0f));
    neg = neg & (side <= tp_splat8(0.0f));
  }
  return tp_bits8((pos | neg | undecided) & (tp_iota8() < tp_splati8((int)(last - i))));
}

/* The boundary correction's factor for one crossing of a side (paper 3.6.2), bounded so that
 * it cannot invent light: -1 where the origin plane (unit normal no, oriented along the segment;
 * oc the segment's origin from the disc centre) does not cut the side's free region (the
 * crossing then takes factor 1, uncounted); 0 where the disc's centre lies behind that plane by
 * more than the tolerance eps, since light leaving the origin face cannot reach the vertex, whatever
 * part of its disc it crosses; else the free area over the part of it the origin face can reach,
 * at most TP_MAX_BOUNDARY_FACTOR (with the centre in front, a whole disc keeps at least half).
 * Unbounded, a vertex hidden under a box read the light its disc met outside the box times up to
 * 1000. */
#define TP_MAX_BOUNDARY_FACTOR 4.0f
TP_FN float tp_boundary_factor(float3 n, float3 u, float3 v, uint clip, float rmax, float area, float3 oc, float3 no,
                               float r, float eps, const TpSectors* sec) {
  const float a = tp_reachable_area(n, u, v, clip, rmax, oc, no, r, sec);
  if (a < 0.0f) return -1.0f;
  if (-tp_dot(oc, no) < -eps) return 0.0f;
  /* A crevice's area is floored at a sixteenth of the disc (host/estimate/disc_clip.cpp): with the
   * factor, a crossing weighs at most 16 times a whole disc's there too. */
  const float cap = tp_fmin(TP_MAX_BOUNDARY_FACTOR, 16.0f * area / (3.14159265358979f * r * r));
  return area < cap * a ? area / a : cap;
}

/* The crossings of one screen (bits: its lanes that cross, x: their points), in ray order, each
 * on its side: dropped when it lies in the part of the disc hidden behind a crease, else its power
 * times (free area / reachable area) when the boundary correction applies. The sectors run on all
 * TP_LANES lanes at once (tp_sector8, lane by lane tp_sector's float operations); each crossing's
 * free radius and origin plane are then read lane by lane, because gathering them into vectors
 * would store lanes one by one and load them back as a vector, which the CPU cannot forward from
 * its store buffer. Only the rare crossing whose origin plane cuts its side's free region
 * computes that area (tp_reachable_area returns -1 early otherwise). It stays out of the
 * screening loop (TP_FN_NOINLINE), so that the loop keeps its registers. */
TP_FN_NOINLINE void tp_screen_hits(TpVertexState* s, uint bits, const TpCrossings8* x, uint i, const TpRays* rays,
                                   const TpSectors* sec, uint flags, uint channels) {
  /* The disc in locals: through the state, every store to the sums would make the compiler
   * reload it. */
  const float3 n = s->n, u = s->u, v = s->v;
  const float r = s->r;
  const tp_i8 lanes = tp_mask8(bits);
  const tp_f8 qu = tp_dot8s(x->qx, x->qy, x->qz, u), qv = tp_dot8s(x->qx, x->qy, x->qz, v);
  const uint fclip = s->front.clip, bclip = s->back.clip;
  /* The crease: a clipped side keeps the crossings inside its free radius of their sector. */
  const uint clipped = bits & ((fclip != TP_NO_CLIP ? ~x->back : 0u) | (bclip != TP_NO_CLIP ? x->back : 0u));
  uint keep = bits;
  if (clipped) {
    const tp_i8 sector = tp_sector8(qu, qv, lanes);
    const tp_f8 qq = tp_dot8(x->qx, x->qy, x->qz, x->qx, x->qy, x->qz);
    for (uint b = clipped; b; b &= b - 1u) {
      const int k = tp_ctz(b);
      const float rho = sec->radii[((x->back >> k & 1u) ? bclip : fclip) + (uint)tp_lane8(sector, k)];
      if (!(tp_flane8(qq, k) < rho * rho)) keep &= ~(1u << k);
    }
  }
  while (keep) { /* the crossings, in ray order */
    const int k = tp_ctz(keep);
    keep &= keep - 1u;
    TpSide* d = (x->back >> k & 1u) ? &s->back : &s->front;
    float f = 1.0f;
    const uint ot = (flags & TP_BOUNDARY_FIX) ? rays->origin[i + (uint)k] : TP_NO_TRI;
    if (ot != TP_NO_TRI) {
      /* The origin plane's normal, oriented along the ray. */
      const float4 n4 = rays->tri_n[ot];
      float3 no = tp_make3(n4.x, n4.y, n4.z);
      const float3 dk = tp_make3(rays->dx[i + (uint)k], rays->dy[i + (uint)k], rays->dz[i + (uint)k]);
      if (tp_dot(no, dk) < 0.0f) no = tp_scale(no, -1.0f);
      const float3 oc = tp_make3(tp_flane8(x->ocx, k), tp_flane8(x->ocy, k), tp_flane8(x->ocz, k));
      const float b = tp_boundary_factor(n, u, v, d->clip, d->rmax, d->area, oc, no, r, s->eps, sec);
      if (b >= 0.0f) {
        f = b;
        ++d->corrected;
      }
      if (!(f > 0.0f)) continue; /* its light cannot reach the vertex: not a crossing of this side */
    }
    tp_side_add(d, f, tp_flane8(qu, k), tp_flane8(qv, k), i + (uint)k, r, rays, channels,
                (flags & TP_DIRECTIONS) != 0u);
    if (s->groups) tp_group_add(s, x->back >> k & 1u, f, i + (uint)k, rays, channels);
  }
}

/* Whether a tile's entry (below) can serve the tile's vertex `slot` (0 .. tile_size - 1): the
 * pairing sets bit slot * 32 / max(tile_size, 32) of en.w for each vertex whose footprint meets
 * the entry's sub-patch. A clear bit means tp_vertex_entry would find no cell: callers skip the
 * call, which saves the visit and leaves the sums the same. */
TP_FN int tp_entry_serves(uint4 en, uint slot, uint tile_size) {
  const uint groups = tile_size > 32u ? tile_size : 32u;
  return (int)((en.w >> (slot * 32u / groups)) & 1u);
}

/* One vertex against one of its tile's entries. An entry pairs the tile with a patch: the cell
 * rectangle covering the footprints of all the tile's discs, packed as
 * (patch, u0 << 16 | u1, v0 << 16 | v1, the vertices it serves: tp_entry_serves). The vertex clips it to its own
 * footprint, then screens the rays of each covered row TP_LANES at a time (tp_screen8), and for each crossing applies
 * the corrections and adds its power on its side. Callers visit a vertex's entries in their stored order, so its sums
 * are the same on every back end. A one-channel (grey) ray sums into the first channel only. With TP_PLUCKER, the
 * Plücker pre-test (tp_plucker8) runs first and a screen none of whose rays pass it is skipped:
 * the same sums, at the pre-test's cost and the skipped screens' saving (bench/pretest.sh). */
TP_FN_INLINE void tp_vertex_entry(TpVertexState* s, uint4 en, const TpRays* rays, const TpSectors* sec,
                                  const TpEstimateParams* prm) {
  const float r = s->r, eps = s->eps;
  const uint flags = prm->flags, channels = prm->channels;
  TP_GLOBAL const uint* cell_start = rays->cell_start;
  TP_GLOBAL const TpPatch* p = &rays->patches[en.x];
  int u0, u1, v0, v1;
  if (!tp_patch_cells(p, s->c, s->n, (int)s->two_sided, r, &u0, &u1, &v0, &v1)) return;
  const int eu0 = (int)(en.y >> 16), eu1 = (int)(en.y & 0xFFFFu);
  const int ev0 = (int)(en.z >> 16), ev1 = (int)(en.z & 0xFFFFu);
  u0 = u0 > eu0 ? u0 : eu0;
  u1 = u1 < eu1 ? u1 : eu1;
  v0 = v0 > ev0 ? v0 : ev0;
  v1 = v1 < ev1 ? v1 : ev1;
  const float r2 = r * r;
  /* The screens work on local copies of the disc: through the state pointer, every store to the
   * sums would make the compiler reload the disc after it (it cannot tell the state from the ray
   * arrays). The sums themselves stay in the state: they change only at a crossing, which most
   * screens do not find, and copying both sides in and out would cost more than all the rows of a
   * visit that finds few rays. */
  const float3 c = s->c, n = s->n;
  const uint mesh = s->mesh;
  const int two_sided = (int)s->two_sided;
  const int concave = (flags & TP_CONCAVE_FIX) ? ((flags & TP_CONCAVE_NEAR) ? 2 : 1) : 0;
  const uint stride = (uint)p->grid.x;
  uint base = (uint)(p->grid.z + v0 * p->grid.x);
  uint cand = s->cand;
  /* The screens read the ray arrays through a copy of their pointers whose address stays here:
   * `rays` itself goes to tp_screen_hits, after which the compiler would reload them every screen. */
  const TpRays screen_rays = *rays;
  const int plucker = (flags & TP_PLUCKER) != 0u;
  TpDiscTriangle tri;
  if (plucker) tri = tp_disc_triangle(n, r);
  for (int row = v0; row <= v1; ++row, base += stride) {
    const uint first = cell_start[base + (uint)u0], last = cell_start[base + (uint)u1 + 1u];
    cand += last > first ? last - first : 0u;
    for (uint i = first; i < last; i += TP_LANES) {
      if (plucker && !tp_plucker8(&screen_rays, i, last, c, &tri)) continue;
      TpCrossings8 x;
      const uint bits = tp_screen8(&screen_rays, i, last, c, n, mesh, two_sided, concave, r2, eps, &x);
      if (bits) tp_screen_hits(s, bits, &x, i, rays, sec, flags, channels);
    }
  }
  s->cand = cand;
}

/* A sum's three channels (a one-channel sum in all three). */
TP_FN float4 tp_sum_out(const TpSum* a, int grey) {
  return tp_make4(a->s[0], grey ? a->s[0] : a->s[1], grey ? a->s[0] : a->s[2], 0.0f);
}

/* Writes the vertex's sums, sums of squares and first moments of both sides, its crossings per side, the segments
 * it tested and the crossings that took the boundary correction's computed area; with TP_DIRECTIONS
 * (in flags), the sides' direction sums. */
TP_FN void tp_vertex_end(const TpVertexState* s, uint v, uint channels, uint flags, const TpOutputs* out) {
  const int grey = channels == 1u;
  out->sum[v] = tp_sum_out(&s->front.sum, grey);
  out->sum_back[v] = tp_sum_out(&s->back.sum, grey);
  out->mom_u[v] = tp_sum_out(&s->front.mu, grey);
  out->mom_v[v] = tp_sum_out(&s->front.mv, grey);
  out->mom_u_back[v] = tp_sum_out(&s->back.mu, grey);
  out->mom_v_back[v] = tp_sum_out(&s->back.mv, grey);
  out->sq[v] = tp_sum_out(&s->front.sq, grey);
  out->sq_back[v] = tp_sum_out(&s->back.sq, grey);
  out->hits[v] = s->front.hits;
  out->hits_back[v] = s->back.hits;
  out->cand[v] = s->cand;
  out->corrected[v] = s->front.corrected + s->back.corrected;
  if (flags & TP_DIRECTIONS)
    for (int a = 0; a < 3; ++a) {
      out->dir[6u * v + (uint)a] = tp_sum_out(&s->front.dir[a], grey);
      out->dir[6u * v + 3u + (uint)a] = tp_sum_out(&s->back.dir[a], grey);
    }
}

TP_NAMESPACE_END
#endif
