// Embree scene construction, the two-nearest-hits filter and the photon random walk.
#include "trace/tracer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cfloat>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "common/counts.h"
#include "common/huge_alloc.h"
#include "common/progress.h"
#include "common/rng.h"
#include "common/vec.h"
#include "disc_math.h"
#include "scene/texture.h"
#include "trace/embree_ray.h"

namespace tpde {
using namespace dev;
namespace {

// Tolerances of the tracer are local: a few ulps of the coordinates and distances involved, so
// that a huge ground plane does not blind small objects (with 1e-6 of the scene's radius, a
// photon leaving a 1e7-unit plane would skip everything within 10 units of its origin). 8 ulps:
// the rounding of a point computed as o + t d is about (|o| + t) FLT_EPSILON, and with the scene
// radius R for both it is of the order of 1e-6 R.
constexpr float kRoundingTol = 8.f * FLT_EPSILON;

float max_abs(const float3& p) { return std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)}); }

// Intersect context carrying the two-nearest state; the filter rejects every candidate so that
// traversal goes on, and keeps the two nearest distinct surfaces (Embree may report a triangle
// more than once, and a robust traversal reports both triangles at a shared edge).
struct TwoHitContext {
  RTCIntersectContext ctx;
  const Scene* scene;
  bool probe;  // probe mode: accept only crease blockers (see probe_blocker)
  float3 n_disc;
  float cos_crease;
  uint32_t skip_geom, skip_prim;
  float dup_tol;       // two reports of one mesh closer than dup_tol + kRoundingTol t are one surface
  const char* convex;  // per mesh: 1 when no segment can need a second hit after hitting it
  // Tracer::tri_nm_: in two-hit queries, prefetched for the nearest hit so far (its first use
  // follows the query); in probes, the candidates' normals.
  const float4* tri_nm;
  Hit h[2];
  int count;
};

void two_hit_filter(const RTCFilterFunctionNArguments* args) {
  auto* c = reinterpret_cast<TwoHitContext*>(const_cast<RTCIntersectContext*>(args->context));
  RTCRay* ray = reinterpret_cast<RTCRay*>(args->ray);
  RTCHit* hit = reinterpret_cast<RTCHit*>(args->hit);
  const uint32_t g = hit->geomID, p = hit->primID;
  if (c->probe) {
    // Photons reflect on the side they arrive from, so a face blocks from either side; its normal
    // is taken on the side that faces the probe. Probes come one at a time or in packets (N lanes).
    for (unsigned i = 0; i < args->N; ++i) {
      if (args->valid[i] != -1) continue;
      const uint32_t gi = RTCHitN_geomID(args->hit, args->N, i), pi = RTCHitN_primID(args->hit, args->N, i);
      const float3 dir{RTCRayN_dir_x(args->ray, args->N, i), RTCRayN_dir_y(args->ray, args->N, i),
                       RTCRayN_dir_z(args->ray, args->N, i)};
      const float4 nm = c->tri_nm[c->scene->meshes[gi].first_tri + pi];  // face_normal, precomputed
      float3 fn{nm.x, nm.y, nm.z};
      const float fd = dot(fn, dir);
      if (fd > 0.f) fn = fn * -1.f;
      if (!(fd != 0.f) || dot(fn, c->n_disc) > c->cos_crease) args->valid[i] = 0;
    }
    return;  // accepted: Embree keeps the nearest blocker
  }
  args->valid[0] = 0;
  if (g == c->skip_geom && p == c->skip_prim) return;
  const float t = ray->tfar;  // the candidate's distance
  for (int k = 0; k < c->count; ++k)
    if (c->h[k].mesh == g && (c->h[k].prim == p || std::fabs(c->h[k].t - t) <= c->dup_tol + kRoundingTol * t)) {
      if (t < c->h[k].t) c->h[k] = Hit{t, g, p, hit->u, hit->v};  // keep the nearer report
      return;
    }
  Hit nh{t, g, p, hit->u, hit->v};
  auto before = [](const Hit& a, const Hit& b) {
    return a.t < b.t || (a.t == b.t && (a.mesh < b.mesh || (a.mesh == b.mesh && a.prim < b.prim)));
  };
  // The photon's next step reads the nearest hit's normal and material: fetching them now overlaps
  // that cache miss (the table is 16 B a triangle, Embree's leaves hold their own copies) with the
  // rest of the traversal.
  if (c->tri_nm && (c->count == 0 || before(nh, c->h[0])))
    __builtin_prefetch(c->tri_nm + c->scene->meshes[g].first_tri + p);
  if (c->count < 2) {
    c->h[c->count++] = nh;
    if (c->count == 2 && before(c->h[1], c->h[0])) std::swap(c->h[0], c->h[1]);
  } else if (before(nh, c->h[1])) {
    c->h[1] = nh;
    if (before(c->h[1], c->h[0])) std::swap(c->h[0], c->h[1]);
  } else {
    return;
  }
  // Accepting a candidate sets tfar to its distance. When it is now the second of two, that is
  // exactly the bound we want: nothing farther can matter. When it is the nearest so far and on a
  // convex mesh, its second hit will never be needed, so nothing beyond it matters either.
  const bool nearest = c->h[0].mesh == g && c->h[0].prim == p && c->h[0].t == t;
  if ((c->count == 2 && c->h[1].mesh == g && c->h[1].prim == p && c->h[1].t == t) ||
      (nearest && c->convex && c->convex[g]))
    args->valid[0] = -1;
}

// Whether every vertex of the mesh lies on or behind the plane of each of its faces (Tracer's
// constructor says why). Each vertex once, not once per corner, since corners share vertices: a
// 3,200-face mesh tests 1,600 points per face instead of 9,600.
bool mesh_is_convex(const Scene& scene, const Mesh& mesh) {
  if (mesh.tri_count > 4096) return false;
  std::vector<uint32_t> ids;
  ids.reserve(size_t(mesh.tri_count) * 3);
  for (uint32_t i = 0; i < mesh.tri_count; ++i)
    for (uint32_t v : scene.triangles[mesh.first_tri + i].v) ids.push_back(v);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  float3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (uint32_t v : ids) {
    const float3 p = scene.positions[v];
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const float tol = 1e-5f * length(hi - lo) + kRoundingTol * std::max(max_abs(lo), max_abs(hi));
  for (uint32_t i = 0; i < mesh.tri_count; ++i) {
    const uint32_t f = mesh.first_tri + i;
    const float3 n = scene.face_normal(f), a = scene.positions[scene.triangles[f].v[0]];
    if (!(dot(n, n) > 0.f)) continue;
    for (uint32_t v : ids)
      if (!(dot(scene.positions[v] - a, n) <= tol)) return false;
  }
  return true;
}

}  // namespace

// The scene's meshes as Embree geometries (id = mesh), each with the two-hit filter.
static std::vector<EmbreeScene::Part> mesh_parts(const Scene& scene) {
  std::vector<EmbreeScene::Part> parts(scene.meshes.size());
  for (size_t m = 0; m < parts.size(); ++m) parts[m] = {scene.meshes[m].first_tri, scene.meshes[m].tri_count};
  return parts;
}

Tracer::Tracer(const Scene& scene, const DistantLights& lights, bool two_sided_emitters)
    : scene_(scene),
      rtc_(scene.positions, triangle_indices(scene), mesh_parts(scene), two_hit_filter),
      emitters_(scene, lights, two_sided_emitters) {
  // Embree built with packets reports a native width; a 16-ray packet then runs on any of them.
  for (RTCDeviceProperty w : {RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED,
                              RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED})
    packets16_ = packets16_ || rtcGetDeviceProperty(rtc_.device(), w) != 0;

  if (emitters_.empty()) throw std::runtime_error("the scene has no emitter with positive power, and no sky or sun");

  // A mesh is convex when all its vertices lie on or behind the plane of each of its faces (a
  // flat wall, a box). A photon that hits such a mesh from the front then travels behind every
  // one of its tangent planes, so it cannot cross the front of any of its discs: the concave
  // correction never needs its second hit. Meshes over 4,096 faces are not tested (kept general).
  // "On" is within 1e-5 of the mesh's own size (not the scene's: a small concave object in a
  // large scene must stay concave) plus the rounding of its coordinates.
  convex_.assign(scene.meshes.size(), 0);
  tbb::parallel_for(size_t(0), scene.meshes.size(),
                    [&](size_t m) { convex_[m] = mesh_is_convex(scene, scene.meshes[m]); });
  for (char c : convex_) convex_count_ += size_t(c);
  tri_nm_.resize(scene.triangles.size());
  for (uint32_t i = 0; i < tri_nm_.size(); ++i) {
    const float3 n = scene.face_normal(i);
    tri_nm_[i] = float4{n.x, n.y, n.z, std::bit_cast<float>(scene.triangles[i].material)};
  }
  surfaces_.resize(scene.materials.size());
  for (size_t i = 0; i < surfaces_.size(); ++i) {
    const Material& m = scene.materials[i];
    surfaces_[i].transmit = m.transmit;
    surfaces_[i].rho = m.reflectance();
    for (int c = 0; c < 3; ++c) surfaces_[i].opaque[c] = 1.f - m.transmit[c];
    surfaces_[i].texture = m.kd_map >= 0 ? &scene.textures[size_t(m.kd_map)] : nullptr;
  }
}

std::array<uint32_t, 2> Tracer::embree_id(uint32_t tri) const {
  if (tri == kNoTri) return {RTC_INVALID_GEOMETRY_ID, 0};
  const uint32_t m = scene_.triangles[tri].mesh;
  return {m, tri - scene_.meshes[m].first_tri};
}

void Tracer::nearest_two(const float3& o, const float3& d, uint32_t skip_tri, Hit hits[2], float reach) const {
  const std::array<uint32_t, 2> skip = embree_id(skip_tri);
  nearest_two_after(o, d, skip[0], skip[1], hits, reach);
}

void Tracer::nearest_two_after(const float3& o, const float3& d, uint32_t skip_geom, uint32_t skip_prim, Hit hits[2],
                               float reach) const {
  TwoHitContext c;
  rtcInitIntersectContext(&c.ctx);
  c.scene = &scene_;
  c.probe = false;
  c.skip_geom = skip_geom, c.skip_prim = skip_prim;
  const float rounding = kRoundingTol * (max_abs(o) + reach);  // of o itself
  c.dup_tol = rounding;
  c.convex = skip_convex_ ? convex_.data() : nullptr;
  c.tri_nm = tri_nm_.data();
  c.count = 0;
  RTCRayHit rh = make_rayhit(o, d, rounding, INFINITY);
  rtcIntersect1(rtc_.get(), &c.ctx, &rh);
  hits[0] = c.count > 0 ? c.h[0] : Hit{};
  hits[1] = c.count > 1 ? c.h[1] : Hit{};
}

namespace {

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
float3 closest_on_triangle(float3 p, float3 a, float3 b, float3 c) {
  float3 ab = b - a, ac = c - a, ap = p - a;
  float d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  float3 bp = p - b;
  float d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  float3 cp = p - c;
  float d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  float denom = va + vb + vc;
  if (!(denom != 0)) return a;  // degenerate triangle
  float v = vb / denom, w = vc / denom;
  return a + ab * v + ac * w;
}

struct NearQuery {
  const Scene* scene;
  float3 p;
  std::vector<uint32_t>* out;
};

bool near_callback(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<NearQuery*>(args->userPtr);
  const uint32_t tri = q->scene->meshes[args->geomID].first_tri + args->primID;
  const Triangle& t = q->scene->triangles[tri];
  float3 c =
      closest_on_triangle(q->p, q->scene->positions[t.v[0]], q->scene->positions[t.v[1]], q->scene->positions[t.v[2]]);
  if (length(c - q->p) <= args->query->radius) q->out->push_back(tri);
  return false;
}

struct AnyNearQuery {
  const Scene* scene;
  float3 p;
  const std::function<bool(uint32_t)>* pick;
  bool found = false;
};

bool any_near_callback(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<AnyNearQuery*>(args->userPtr);
  if (q->found) return false;
  const uint32_t tri = q->scene->meshes[args->geomID].first_tri + args->primID;
  if (!(*q->pick)(tri)) return false;
  const Triangle& t = q->scene->triangles[tri];
  const float3 c =
      closest_on_triangle(q->p, q->scene->positions[t.v[0]], q->scene->positions[t.v[1]], q->scene->positions[t.v[2]]);
  if (!(length(c - q->p) <= args->query->radius)) return false;
  q->found = true;
  args->query->radius = 0.f;  // nothing more to find: the traversal prunes what is left
  return true;
}

// Embree's point query of the sphere (p, radius), `callback` called with `user` per primitive.
void point_query(RTCScene scene, const float3& p, float radius, RTCPointQueryFunction callback, void* user) {
  RTCPointQuery q;
  q.x = p.x, q.y = p.y, q.z = p.z, q.time = 0.f, q.radius = radius;
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  rtcPointQuery(scene, &q, &ctx, callback, user);
}

}  // namespace

bool Tracer::any_face_near(const float3& p, float radius, const std::function<bool(uint32_t)>& pick) const {
  AnyNearQuery nq{&scene_, p, &pick};
  point_query(rtc_.get(), p, radius, any_near_callback, &nq);
  return nq.found;
}

void Tracer::faces_near(const float3& p, float radius, std::vector<uint32_t>& out) const {
  NearQuery nq{&scene_, p, &out};
  point_query(rtc_.get(), p, radius, near_callback, &nq);
}

namespace {

// The filter's context for crease probes of a disc of normal n_disc (two_hit_filter, probe mode);
// tri_nm: the tracer's per-triangle normals.
void init_probe(TwoHitContext& c, const Scene& scene, const float4* tri_nm, const float3& n_disc, float cos_crease) {
  rtcInitIntersectContext(&c.ctx);
  c.scene = &scene;
  c.probe = true;
  c.convex = nullptr;
  c.tri_nm = tri_nm;
  c.n_disc = n_disc;
  c.cos_crease = cos_crease;
}

}  // namespace

float Tracer::probe_blocker(const float3& o, const float3& d, float tmax, const float3& n_disc,
                            float cos_crease) const {
  TwoHitContext c;
  init_probe(c, scene_, tri_nm_.data(), n_disc, cos_crease);
  RTCRayHit rh = make_rayhit(o, d, 0.f, tmax);
  rtcIntersect1(rtc_.get(), &c.ctx, &rh);
  return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? tmax : std::min(rh.ray.tfar, tmax);
}

void Tracer::probe_blockers(const float3& o, const float3* d, int count, float tmax, const float3& n_disc,
                            float cos_crease, float* out) const {
  if (!packets16_) {
    for (int k = 0; k < count; ++k) out[k] = probe_blocker(o, d[k], tmax, n_disc, cos_crease);
    return;
  }
  TwoHitContext c;
  init_probe(c, scene_, tri_nm_.data(), n_disc, cos_crease);
  c.ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  for (int k0 = 0; k0 < count; k0 += 16) {
    alignas(64) int valid[16];
    alignas(64) RTCRayHit16 rh;
    for (int i = 0; i < 16; ++i) {
      const int k = k0 + i;
      valid[i] = k < count ? -1 : 0;
      const float3 dk = k < count ? d[k] : float3{0.f, 0.f, 1.f};
      rh.ray.org_x[i] = o.x, rh.ray.org_y[i] = o.y, rh.ray.org_z[i] = o.z;
      rh.ray.dir_x[i] = dk.x, rh.ray.dir_y[i] = dk.y, rh.ray.dir_z[i] = dk.z;
      rh.ray.tnear[i] = 0.f, rh.ray.tfar[i] = tmax, rh.ray.time[i] = 0.f;
      rh.ray.mask[i] = 0xFFFFFFFFu, rh.ray.id[i] = unsigned(i), rh.ray.flags[i] = 0;
      rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID, rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, rtc_.get(), &c.ctx, &rh);
    for (int i = 0; i < 16 && k0 + i < count; ++i)
      out[k0 + i] = rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID ? tmax : std::min(rh.ray.tfar[i], tmax);
  }
}

double Tracer::open_fraction() const {
  constexpr int kRays = 1024;
  const float near = 1e-5f * scene().radius;
  int open = 0;
  for (int i = 0; i < kRays; ++i) {  // a Fibonacci spiral: evenly spread, deterministic
    const float z = 1.f - (2.f * float(i) + 1.f) / float(kRays), rho = std::sqrt(std::max(0.f, 1.f - z * z));
    const float phi = float(i) * 2.39996323f;
    Hit h[2];
    nearest_two(float3{0.f, 0.f, 0.f}, float3{rho * std::cos(phi), rho * std::sin(phi), z}, kNoTri, h);
    // A face through the centre itself (a floor at the bounding box's mid-height) encloses
    // nothing: the ray goes on past it.
    const Hit& first = h[0].t > near ? h[0] : h[1];
    open += first.mesh == kNoMesh;
  }
  return double(open) / kRays;
}

namespace {

std::array<float, 3> reflectance_at(const Tracer::Surface& sf, const Scene& s, uint32_t tri, float bu, float bv) {
  if (!sf.texture) return sf.rho;
  const Triangle& T = s.triangles[tri];
  float2 uv[3];
  for (int k = 0; k < 3; ++k) uv[k] = T.t[k] >= 0 ? s.texcoords[size_t(T.t[k])] : float2{0.f, 0.f};
  const float w0 = 1.f - bu - bv;
  const std::array<float, 3> x = sample_texture(*sf.texture, w0 * uv[0].x + bu * uv[1].x + bv * uv[2].x,
                                                w0 * uv[0].y + bu * uv[1].y + bv * uv[2].y);
  return {sf.opaque[0] * x[0], sf.opaque[1] * x[1], sf.opaque[2] * x[2]};
}

}  // namespace

void Tracer::trace_photon(const TraceConfig& cfg, uint64_t index, std::vector<Segment>& segs, TraceStats& st) const {
  PhotonSampler rng(cfg.seed, index, cfg.sobol, cfg.replicate);
  // The source in proportion to its power, a start point and a direction (emitters.h); the
  // power carried is in units of the scene's luminance power P (power_scale()): about 1/N
  // whatever the scene's units, where floats neither overflow nor lose bits to denormals.
  const Emission em = emitters_.sample(rng, cfg.total_photons);
  if (cfg.groups) {
    const LightGroups& g = *cfg.groups;
    if ((em.tri != kNoTri ? g.of_triangle(em.tri) : em.sun ? g.sun() : g.sky()) != cfg.group) return;
  }
  float3 pos = em.pos, dir = em.dir;
  float phi[3] = {em.phi[0], em.phi[1], em.phi[2]};
  uint32_t tri = em.tri;
  // The triangle the segment leaves, as Embree names it: the hit's own (mesh, prim) after a bounce,
  // so that the next query needs no look-up in the scene's triangle table (a cache miss a segment).
  auto [skip_geom, skip_prim] = embree_id(tri);
  const bool local = em.tri != kNoTri;
  ++st.photons;
  (local ? st.local_photons : st.distant_photons) += 1;
  float reach = 0.f;     // length of the segment that ended at pos
  bool bounced = false;  // a diffuse bounce so far: the light is indirect from here on
  uint64_t traced = 0;   // segments of this photon, stored or not
  for (uint64_t bounce = 0;; ++bounce) {
    Hit h[2];
    nearest_two_after(pos, dir, skip_geom, skip_prim, h, reach);
    Segment s;
    s.o[0] = pos.x, s.o[1] = pos.y, s.o[2] = pos.z;
    s.d[0] = dir.x, s.d[1] = dir.y, s.d[2] = dir.z;
    s.t1 = h[0].t;
    // After a convex mesh, the second surface is never needed (see convex_): the segment
    // ends at its first hit for every purpose, including the bucket slabs.
    const bool convex_hit = h[0].mesh != kNoMesh && skip_convex_ && convex_[h[0].mesh];
    s.t2 = convex_hit ? h[0].t : h[1].t;
    st.convex_first_hits += convex_hit;
    s.w[0] = phi[0], s.w[1] = phi[1], s.w[2] = phi[2];
    s.origin_tri = tri;
    s.hit_mesh = h[0].mesh;
    ++traced;
    if (bounced || !cfg.indirect_only) segs.push_back(s);
    if (h[0].mesh == kNoMesh) {
      ++st.escaped;
      st.local_escaped += local;
      if (bounce == 0) (local ? st.lost : st.distant_missed) += 1;
      break;
    }
    // Through the glass, a diffuse bounce, or absorbed: Russian roulette on luminance
    // (paper 3.3.3), so that a surviving photon's power keeps its luminance.
    tri = scene_.meshes[h[0].mesh].first_tri + h[0].prim;
    skip_geom = h[0].mesh, skip_prim = h[0].prim;
    const float4 nm = tri_nm_[tri];  // one load: the hit triangle's normal and material
    if (cfg.count_back_hits && nm.x * dir.x + nm.y * dir.y + nm.z * dir.z > 0.f) ++st.back_hits[tri];
    const Surface& sf = surfaces_[std::bit_cast<uint32_t>(nm.w)];
    const std::array<float, 3> rho = reflectance_at(sf, scene_, tri, h[0].u, h[0].v);
    const std::array<float, 3> ft{phi[0] * sf.transmit[0], phi[1] * sf.transmit[1], phi[2] * sf.transmit[2]};
    const std::array<float, 3> fr{phi[0] * rho[0], phi[1] * rho[1], phi[2] * rho[2]};
    const float lum = luminance(std::array<float, 3>{phi[0], phi[1], phi[2]});
    const float Pt = luminance(ft) / lum, S = luminance(fr) / lum;
    const float u = Pt > 0.f || S > 0.f ? rng.next_float() : 1.f;
    const bool through = u < Pt;
    if (!through && !(u < Pt + S)) break;
    if (bounce + 1 >= cfg.max_bounces) {
      ++st.capped;
      break;
    }
    pos = pos + dir * h[0].t;
    reach = h[0].t;
    if (through) {  // straight on, from the pane: a new segment that leaves the glass triangle
      for (int ch = 0; ch < 3; ++ch) phi[ch] = ft[ch] / Pt;
      continue;
    }
    for (int ch = 0; ch < 3; ++ch) phi[ch] = fr[ch] / S;
    bounced = true;
    float3 hn{nm.x, nm.y, nm.z};
    if (dot(hn, dir) > 0.f) hn = hn * -1.f;  // reflect on the side the photon arrived from
    dir = cosine_direction(hn, rng.next_float(), rng.next_float());
  }
  if (local) st.local_segments += traced;
}

TraceStats Tracer::trace(const TraceConfig& cfg, Segments& out, Progress* progress) const {
  // Blocks of photons in index order, traced in parallel and appended to `out` in order by a
  // pipeline: at most kTokensPerThread blocks per thread are in flight, so the memory beside `out`
  // stays a few MiB per thread (tracing every block into its own array first held every segment
  // twice). Each block's array is freed once appended.
  constexpr uint64_t kBlock = 4096;
  constexpr size_t kTokensPerThread = 4;
  struct Block {
    uint64_t first = 0, count = 0;
    std::vector<Segment> segs;
    TraceStats st;
  };
  const uint64_t nblocks = ceil_div(cfg.count, kBlock);
  uint64_t next = 0;
  TraceStats total;
  if (cfg.count_back_hits) total.back_hits.assign(scene_.triangles.size(), 0);
  tbb::parallel_pipeline(
      kTokensPerThread * size_t(tbb::this_task_arena::max_concurrency()),
      tbb::make_filter<void, Block*>(tbb::filter_mode::serial_in_order, [&](tbb::flow_control& fc) -> Block* {
        if (next == nblocks) {
          fc.stop();
          return nullptr;
        }
        auto* b = new Block;
        b->first = next * kBlock;
        b->count = std::min(kBlock, cfg.count - b->first);
        ++next;
        return b;
      }) & tbb::make_filter<Block*, Block*>(tbb::filter_mode::parallel, [&](Block* b) {
        b->segs.reserve(size_t(3 * b->count));
        if (cfg.count_back_hits) b->st.back_hits.assign(scene_.triangles.size(), 0);
        for (uint64_t k = 0; k < b->count; ++k) trace_photon(cfg, cfg.first_photon + b->first + k, b->segs, b->st);
        if (progress) progress->add(b->count);
        return b;
      }) & tbb::make_filter<Block*, void>(tbb::filter_mode::serial_in_order, [&](Block* b) {
        std::unique_ptr<Block> own(b);
        out.insert(out.end(), b->segs.begin(), b->segs.end());
        b->st.segments = b->segs.size();
        total += b->st;
      }));
  return total;
}

TraceStats& TraceStats::operator+=(const TraceStats& s) {
  photons += s.photons, segments += s.segments;
  escaped += s.escaped, capped += s.capped, lost += s.lost;
  local_photons += s.local_photons, local_segments += s.local_segments;
  local_escaped += s.local_escaped;
  distant_photons += s.distant_photons, distant_missed += s.distant_missed;
  convex_first_hits += s.convex_first_hits;
  if (back_hits.size() < s.back_hits.size()) back_hits.resize(s.back_hits.size(), 0);
  for (size_t m = 0; m < s.back_hits.size(); ++m) back_hits[m] += s.back_hits[m];
  return *this;
}

}  // namespace tpde
