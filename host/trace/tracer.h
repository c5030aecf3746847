// Photon tracing with Embree 3 (paper 3.3): photons leave the emitters (emitters.h) chosen in
// proportion to their power; at a surface they pass straight through thin glass with probability
// lum(phi T) / lum(phi) or bounce diffusely with probability lum(phi rho) / lum(phi) (rho from Kd
// or the texture at the hit), and every segment is stored with its first and second surface hits
// found in one traversal. A photon that passes through glass starts a new segment at the pane.
#pragma once
#include <embree3/rtcore.h>

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include <tpde/scene.h>
#include "trace/embree_scene.h"
#include "trace/emitters.h"
#include "trace/light_groups.h"
#include "trace/segment.h"

namespace tpde {

class Progress;

struct TraceConfig {
  uint64_t seed = 1;
  uint64_t first_photon = 0;  // photons [first_photon, first_photon + count) of total_photons
  uint64_t count = 0;
  uint64_t total_photons = 0;  // normalises the power each photon carries
  uint64_t max_bounces = 64;
  bool count_back_hits = false;  // count, per scene triangle, the segments that hit it from behind
  bool sobol = false;            // the first draws of each photon from scrambled Sobol (photon_sampler.h)
  uint64_t replicate = 0;        // the Sobol scramble's replicate (photon_sampler.h): the pass, over the rounds
  bool indirect_only = false;    // store only segments after a diffuse bounce (the direct light comes from rays)
  // With light groups, only the photons of group `group` are traced (the others are skipped, not
  // counted): a pass traces each group's in turn, so that its segments come out grouped.
  const LightGroups* groups = nullptr;
  uint16_t group = 0;
};

struct TraceStats {
  uint64_t photons = 0;
  uint64_t segments = 0;
  uint64_t escaped = 0;  // segments that left the scene
  uint64_t capped = 0;   // photons stopped by the bounce cap while still alive
  // Photons of the scene's own emitters (triangles): their count, those whose first segment hit
  // nothing, their segments and those of their segments that left the scene (the leak figure).
  uint64_t local_photons = 0, lost = 0, local_segments = 0, local_escaped = 0;
  uint64_t distant_photons = 0, distant_missed = 0;  // sky and sun photons; those that missed the scene
  uint64_t convex_first_hits = 0;                    // segments whose second hit was not searched (convex first hit)
  std::vector<uint64_t> back_hits;  // per scene triangle, with TraceConfig::count_back_hits: hits on its back
  TraceStats& operator+=(const TraceStats& s);
};

struct Hit {
  float t = kNoHit;
  uint32_t mesh = kNoMesh;
  uint32_t prim = 0;   // triangle index within the mesh
  float u = 0, v = 0;  // barycentric coordinates of the hit (Embree's: weights of corners 1 and 2)
};

class Tracer {
 public:
  // two_sided_emitters: emitting triangles emit from both sides (their power doubled), not only
  // along the counter-clockwise normal.
  explicit Tracer(const Scene& scene, const DistantLights& lights = {}, bool two_sided_emitters = false);
  Tracer(const Tracer&) = delete;
  Tracer& operator=(const Tracer&) = delete;

  // Traces the photons of cfg; segments are appended in photon order (deterministic).
  TraceStats trace(const TraceConfig& cfg, Segments& out, Progress* progress = nullptr) const;

  // The two nearest distinct surfaces along o + t d, ignoring triangle skip_tri (kNoTri: none) and
  // anything nearer than the rounding of o. `reach` is the length of the segment that ended at o
  // (0 for a point sampled on a triangle or a distant light's disc): o carries its rounding too.
  void nearest_two(const float3& o, const float3& d, uint32_t skip_tri, Hit hits[2], float reach = 0.f) const;

  // Distance along o + t d (t <= tmax) to the first face that hides what lies behind it from a
  // disc of normal n_disc: its normal, on the side facing the probe, more than the crease angle
  // away from n_disc (cos_crease). tmax when there is none. Used by the crease correction.
  float probe_blocker(const float3& o, const float3& d, float tmax, const float3& n_disc, float cos_crease) const;
  // probe_blocker along `count` directions from one origin, into tmax_out[k]: Embree packets of 16
  // (coherent rays from one point traverse together), or one ray at a time where Embree was built
  // without packets. The same blockers as probe_blocker, to Embree's rounding.
  void probe_blockers(const float3& o, const float3* d, int count, float tmax, const float3& n_disc, float cos_crease,
                      float* out) const;

  // Scene triangles within `radius` of p (exact point-triangle distance), appended to out.
  void faces_near(const float3& p, float radius, std::vector<uint32_t>& out) const;
  // Whether some scene triangle that `pick` accepts lies within `radius` of p: pick runs first,
  // the distance only for what it accepts, and the query ends at the first such triangle.
  bool any_face_near(const float3& p, float radius, const std::function<bool(uint32_t)>& pick) const;

  // The fraction of 1,024 rays from the scene centre (evenly spread over the sphere of
  // directions) that hit nothing: 0 for a scene that looks closed from its centre.
  double open_fraction() const;

  // The scene's emitted luminance power P in W (triangles, sky and sun): segment powers are in
  // units of P.
  double power_scale() const { return emitters_.total_luminance(); }
  const Scene& scene() const { return scene_; }
  size_t convex_meshes() const { return convex_count_; }
  // Off: search every segment's second hit (the tests compare both ways).
  void set_skip_convex_second_hits(bool on) { skip_convex_ = on; }
  // The light groups the solve's passes trace in turn (trace_pass; null: none), not owned.
  void set_groups(const LightGroups* g) { groups_ = g; }
  const LightGroups* groups() const { return groups_; }

  // What a surface does to a photon: the fraction passing straight through, and the diffuse
  // reflectance (1 - T) Kd, or (1 - T) times the texture at the hit.
  struct Surface {
    std::array<float, 3> transmit, rho, opaque;  // opaque = 1 - transmit
    const Texture* texture;
  };

 private:
  // Scene triangle tri (kNoTri: none) as Embree names it: (mesh, triangle within the mesh), or
  // (RTC_INVALID_GEOMETRY_ID, 0).
  std::array<uint32_t, 2> embree_id(uint32_t tri) const;
  // nearest_two, skipping triangle skip_prim of mesh skip_geom (RTC_INVALID_GEOMETRY_ID: none).
  void nearest_two_after(const float3& o, const float3& d, uint32_t skip_geom, uint32_t skip_prim, Hit hits[2],
                         float reach) const;
  // One photon's random walk (photon `index` of cfg), its segments appended to segs.
  void trace_photon(const TraceConfig& cfg, uint64_t index, std::vector<Segment>& segs, TraceStats& st) const;

  const Scene& scene_;
  EmbreeScene rtc_;         // a geometry per mesh, with the two-hit filter
  bool packets16_ = false;  // Embree was built with ray packets
  Emitters emitters_;
  std::vector<char> convex_;       // per mesh
  std::vector<float4> tri_nm_;     // per triangle: unit normal, material (bits)
  std::vector<Surface> surfaces_;  // per material
  size_t convex_count_ = 0;
  bool skip_convex_ = true;
  const LightGroups* groups_ = nullptr;
};

}  // namespace tpde
