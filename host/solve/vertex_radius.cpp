// The per-vertex radius from the pilot (vertex_radius.h).
#include "solve/vertex_radius.h"

#include <tbb/parallel_for.h>
#include <nanoflann.hpp>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <memory>

#include "common/vec.h"
#include "estimate/disc_estimator.h"
#include "solve/pilot_reps.h"

namespace tpde {
namespace {

// The relative bias of a tangent disc of radius r on a surface of curvature k is taken as
// kCurvatureBias (k r)^2: the inside of a sphere reads -1.8% at r k = 0.15 (docs/accuracy.md).
constexpr double kCurvatureBias = 0.8;
// Crossings of the wide disc below which the pilot tells nothing reliable about the vertex (its
// variance and ring test rest on them): the vertex keeps the scene-wide rule's radius.
constexpr uint64_t kMinPilotHits = 64;

// The pilot's sums on the discs `clips` at every vertex, on the CPU, with the free areas.
struct PilotSums {
  VertexSums sums;
  std::vector<float> area, area_back;
};
PilotSums pilot_sums(const Scene& scene, const SampleMesh& mesh, const Segments& pilot, DiscClips clips,
                     const Options& o, int channels) {
  auto cpu = make_cpu_estimator();
  const float r = clips.radius.empty() ? 0.f : clips.radius[0];
  DiscSetup setup = disc_setup(o, r, scene.radius, channels, pilot.size());
  setup.flags &= ~TP_DIRECTIONS;  // the pilot reads the sums alone
  DiscEstimator est(*cpu, mesh, std::move(clips), scene.face_normals(), setup);
  PilotSums p{VertexSums(mesh.size()), est.disc_area(), est.disc_area_back()};
  PassCounters pc;
  est.add_pass(pilot, p.sums, pc, "", {});
  return p;
}

// The representatives of one mesh (indices into the representatives' sub-mesh), for a kd-tree:
// a vertex pools and interpolates only its own mesh's, so each mesh has its own tree (on a scene
// of many meshes, a tree of all of them returned mostly neighbours of other meshes).
struct MeshPoints {
  const SampleMesh& m;
  std::vector<uint32_t> ids;
  size_t kdtree_get_point_count() const { return ids.size(); }
  float kdtree_get_pt(size_t i, size_t d) const {
    const float3& p = m.pos[ids[i]];
    return d == 0 ? p.x : d == 1 ? p.y : p.z;
  }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using Tree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, MeshPoints>, MeshPoints, 3, uint32_t>;

// Per mesh, its representatives' kd-tree (null for a mesh without any).
struct MeshTrees {
  std::vector<std::unique_ptr<MeshPoints>> points;
  std::vector<std::unique_ptr<Tree>> trees;
  MeshTrees(const SampleMesh& sub, size_t meshes) : points(meshes), trees(meshes) {
    for (size_t j = 0; j < sub.size(); ++j) {
      auto& p = points[sub.mesh[j]];
      if (!p) p = std::make_unique<MeshPoints>(MeshPoints{sub, {}});
      p->ids.push_back(uint32_t(j));
    }
    for (size_t m = 0; m < meshes; ++m)
      if (points[m])  // nanoflann builds the index in the constructor
        trees[m] = std::make_unique<Tree>(3, *points[m], nanoflann::KDTreeSingleIndexAdaptorParams(16));
  }
  // The representatives of mesh m within sqrt(r2) of q, as (index into the sub-mesh, squared
  // distance), in the tree's order (unsorted; the same on every run).
  void near(uint32_t m, const float q[3], float r2, std::vector<std::pair<uint32_t, float>>& out) const {
    out.clear();
    if (m >= trees.size() || !trees[m]) return;
    trees[m]->radiusSearch(q, r2, out, nanoflann::SearchParams(32, 0.f, false));
    for (auto& it : out) it.first = points[m]->ids[it.first];
  }
};

// One vertex's ring test: beta = (annulus mean - inner mean) / disc mean, and its variance.
struct Ring {
  double beta = 0, var = 0;  // var 0: no crossings, no information
  double v = 0;              // relative variance of the wide disc's estimate
  uint64_t hits = 0;         // the wide disc's crossings on the lit side
};

Ring ring_test(const PilotSums& wide, const PilotSums& inner, size_t v) {
  Ring g;
  // The lit side, and on it the brightest channel.
  const bool back = luminance(wide.sums.back[v].sum) > luminance(wide.sums.front[v].sum);
  const SideSums& w = wide.sums.side(v, back);
  const auto &s1 = w.sum, &q1 = w.sq;
  const auto& s2 = inner.sums.side(v, back).sum;
  const double a1 = back ? wide.area_back[v] : wide.area[v], a2 = back ? inner.area_back[v] : inner.area[v];
  const int c = int(std::max_element(s1.begin(), s1.end()) - s1.begin());
  if (!(s1[c] > 0) || !(a1 > a2)) return g;
  g.v = q1[c] / (s1[c] * s1[c]);
  g.hits = w.hits;
  // The means of the inner region and of the annulus around it, relative to the whole's.
  const double e = s1[c] / a1, e_in = s2[c] / a2, e_out = (s1[c] - s2[c]) / (a1 - a2);
  g.beta = (e_out - e_in) / e;
  // Var of each part's mean relative to e: v times the whole's area over the part's.
  g.var = g.v * (a1 / a2 + a1 / (a1 - a2));
  return g;
}

// Per vertex, the curvature of its surface: the largest |n_a - n_b| / |p_a - p_b| over the mesh
// edges at it (the angle its normal turns per unit length; 0 on a flat surface).
std::vector<float> curvature(const SampleMesh& m) {
  std::vector<float> k(m.size(), 0.f);
  for (const auto& t : m.tris)
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = t[e], b = t[(e + 1) % 3];
      const float len = length(m.pos[a] - m.pos[b]);
      if (!(len > 0.f)) continue;
      const float c = length(m.nrm[a] - m.nrm[b]) / len;
      k[a] = std::max(k[a], c), k[b] = std::max(k[b], c);
    }
  return k;
}

}  // namespace

RadiusBounds radius_bounds(float r0) { return RadiusBounds{0.25f * r0, 5.f * r0, r0}; }

float median_radius(std::vector<float> radii) {
  if (radii.empty()) return 0.f;
  std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
  return radii[radii.size() / 2];
}

std::vector<float> pilot_radii(const Scene& scene, const SampleMesh& mesh, const Segments& pilot,
                               uint64_t pilot_photons, uint64_t photons, RadiusBounds bounds, const Options& o,
                               int channels, const WideDiscs& wide_discs, float rep_spacing) {
  const size_t n = mesh.size();
  const float rw = bounds.r_max;
  const float cos_crease = std::cos(float(o.crease_degrees) * float(M_PI) / 180.f);
  // The wide and inner estimates and the ring tests run on the representatives alone
  // (pilot_reps.h): at the scale of the wide disc their fields are smooth.
  assert(rep_spacing < 0.5f);  // a vertex's interpolation reaches its representative
  const PilotReps reps = choose_pilot_reps(mesh, rep_spacing * rw);
  const size_t nr = reps.ids.size();
  SampleMesh sub;
  for (const uint32_t v : reps.ids) {
    sub.pos.push_back(mesh.pos[v]), sub.nrm.push_back(mesh.nrm[v]);
    sub.mesh.push_back(mesh.mesh[v]), sub.material.push_back(mesh.material[v]);
  }
  // Two copies of the wide discs at most: the caller's, and the inner cut or the wide estimate's.
  const DiscClips& rep_discs = wide_discs(reps.ids);
  const PilotSums inner =
      pilot_sums(scene, sub, pilot, clamp_clips(rep_discs, std::vector<float>(nr, rw / std::sqrt(2.f))), o, channels);
  const PilotSums wide = pilot_sums(scene, sub, pilot, rep_discs, o, channels);
  std::vector<Ring> ring(nr);
  for (size_t k = 0; k < nr; ++k) ring[k] = ring_test(wide, inner, k);
  // Each vertex pools the ring tests of the representatives within rw on its mesh whose normals
  // are within the crease angle of its own.
  uint32_t meshes = 0;
  for (const uint32_t m : mesh.mesh) meshes = std::max(meshes, m + 1);
  const MeshTrees trees(sub, meshes);
  const double share = double(std::max<uint64_t>(pilot_photons, 1)) / double(std::max<uint64_t>(photons, 1));
  const std::vector<float> k = curvature(mesh);
  // A vertex that is no representative: the noise and crossings of the lit representatives within
  // twice the spacing that it could have joined (pilot_reps.h; its own is among them), weighted by
  // (1 - d / rn) / d^2: a field that is continuous, and equal to a representative's own at it,
  // where the representative's alone drew patches; and the share of the weight that is lit.
  const float rn = 2.f * rep_spacing * rw, cos_tilt = float(std::cos(kRepMaxTiltDegrees * M_PI / 180.0));
  auto interpolated_noise = [&](size_t v) {
    thread_local std::vector<std::pair<uint32_t, float>> near;
    const float q[3] = {mesh.pos[v].x, mesh.pos[v].y, mesh.pos[v].z};
    trees.near(mesh.mesh[v], q, rn * rn, near);
    double wsum = 0, wlit = 0, hits = 0, var = 0;
    for (const auto& it : near) {
      const uint32_t j = it.first;
      if (dot(sub.nrm[j], mesh.nrm[v]) < cos_tilt) continue;  // its own mesh's (MeshTrees)
      const double d2 = std::max(double(it.second), 1e-6 * double(rn) * double(rn));
      const double w = std::max(0.0, 1.0 - std::sqrt(d2) / double(rn)) / d2;
      wsum += w;
      if (ring[j].var == 0) continue;
      wlit += w;
      var += w * ring[j].v;
      hits += w * double(ring[j].hits);
    }
    Ring g;
    if (!(wlit > 0.5 * wsum)) return g;  // mostly unlit (or no annulus) around: as no crossing
    g.v = var / wlit;
    g.hits = uint64_t(hits / wlit);
    g.var = 1;
    return g;
  };
  std::vector<float> r(n, rw);
  tbb::parallel_for(size_t(0), n, [&](size_t v) {
    const bool is_rep = reps.ids[reps.of[v]] == v;
    const Ring own = is_rep ? ring[reps.of[v]] : interpolated_noise(v);
    // No pilot crossing (no light within r_max), or no annulus (a free region within r_max /
    // sqrt 2), at a representative or for most of the weight around a vertex: the widest disc.
    if (own.var == 0) return;
    // Too few crossings to measure the noise or the curvature: the scene-wide rule.
    if (own.hits < kMinPilotHits) {
      r[v] = bounds.r_rule;
      return;
    }
    thread_local std::vector<std::pair<uint32_t, float>> near;
    const float q[3] = {mesh.pos[v].x, mesh.pos[v].y, mesh.pos[v].z};
    trees.near(mesh.mesh[v], q, rw * rw, near);
    double wsum = 0, bsum = 0;
    for (const auto& it : near) {
      const uint32_t j = it.first;
      if (dot(sub.nrm[j], mesh.nrm[v]) < cos_crease || ring[j].var == 0) continue;  // its own mesh's
      wsum += 1.0 / ring[j].var;
      bsum += ring[j].beta / ring[j].var;
    }
    // beta^2 less the pooled estimate's variance (the mean of its square is beta^2 plus it);
    // none when no representative around has a ring test (then only the curvature counts).
    const double beta = wsum > 0 ? bsum / wsum : 0.0;
    const double beta2 = wsum > 0 ? std::max(0.0, beta * beta - 1.0 / wsum) : 0.0;
    // The surface's own curvature adds its bias at rw (a knob, a column: the disc counts photons
    // that pass beside the surface).
    const double kr = double(k[v]) * rw;
    const double bias = std::sqrt(beta2) + kCurvatureBias * kr * kr;
    const double a = own.v * share;  // relative variance at rw with the run's photons
    if (!(bias > 0)) return;
    const double x = std::cbrt(a / (2.0 * bias * bias));  // (r / rw)^2 at the optimum
    r[v] = std::clamp(float(double(rw) * std::sqrt(x)), bounds.r_min, bounds.r_max);
  });
  return r;
}

std::vector<float> pilot_radii(const Scene& scene, const SampleMesh& mesh, const Segments& pilot,
                               uint64_t pilot_photons, uint64_t photons, RadiusBounds bounds, const Options& o,
                               int channels, const DiscClips& wide, float rep_spacing) {
  DiscClips held;
  const WideDiscs of = [&](const std::vector<uint32_t>& ids) -> const DiscClips& {
    std::vector<float> r(ids.size());
    for (size_t k = 0; k < ids.size(); ++k) r[k] = wide.radius[ids[k]];
    return held = clamp_clips(wide, r, &ids);
  };
  return pilot_radii(scene, mesh, pilot, pilot_photons, photons, bounds, o, channels, of, rep_spacing);
}

}  // namespace tpde
