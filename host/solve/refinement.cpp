// The adaptive refinement (--refine auto, after the passes): rounds of splitting the sample mesh
// where neighbouring vertices' irradiance disagrees beyond their noise (refine_criterion,
// scene/adaptive_refine.h), each round's new vertices estimated from the same photons as the
// others (refine_adaptively).
#include "solve/refinement.h"

#include <chrono>

#include "common/counts.h"
#include "common/vec.h"
#include "estimate/disc_estimator.h"
#include "scene/adaptive_refine.h"
#include "solve/rounds.h"

namespace tpde {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Appends the sums of vertices estimated after the first ones.
void append_sums(VertexSums& all, const VertexSums& more) {
  auto cat = [](auto& a, const auto& b) { a.insert(a.end(), b.begin(), b.end()); };
  cat(all.sum, more.sum), cat(all.sum_back, more.sum_back);
  cat(all.mom_u, more.mom_u), cat(all.mom_v, more.mom_v), cat(all.mom_u_back, more.mom_u_back);
  cat(all.mom_v_back, more.mom_v_back);
  cat(all.sq, more.sq), cat(all.sq_back, more.sq_back);
  cat(all.hits, more.hits), cat(all.hits_back, more.hits_back), cat(all.cand, more.cand);
  cat(all.corrected, more.corrected);
}

constexpr uint64_t kDefaultMaxVertices = 500000;

// The refinement's criterion from the current estimate: per vertex the luminance of E on its lit
// side and its standard error (side_stderr, from the sums of squares of issue 15; the luminance of
// the channels' errors, which bounds the error of the luminance). Triangles are split where
// vertices disagree by more than 3 combined standard errors (noise alone: about 1 pair in 370),
// edges longer than 8 r always (light can change unseen inside them), edges up to r never (discs
// closer than r share most crossings).
RefineCriterion refine_criterion(const VertexSums& sums, const DiscSides& d, double power, float r, uint64_t photons,
                                 size_t budget) {
  RefineCriterion c;
  c.min_edge = r;
  c.coarse_edge = 8 * r;
  c.max_vertices = budget;
  const size_t n = sums.size();
  const double np = double(std::max<uint64_t>(photons, 1));
  c.value.resize(n);
  c.sigma.resize(n);
  auto lum = [](const std::array<double, 3>& x) { return luminance({float(x[0]), float(x[1]), float(x[2])}); };
  for (size_t v = 0; v < n; ++v) {
    std::array<double, 3> f, b;
    vertex_irradiance(sums, d, v, power, r, f, b);
    const bool back = lum(b) > lum(f);
    const auto& fits = back ? d.fit_back : d.fit;
    const std::array<double, 3>* row = fits.empty() ? nullptr : &fits[v];
    std::array<double, 3> se;
    for (int k = 0; k < 3; ++k)
      se[k] = back ? side_stderr(sums.sum_back[v][k], sums.sq_back[v][k], row, power, d.area_back[v], r, np)
                   : side_stderr(sums.sum[v][k], sums.sq[v][k], row, power, d.area[v], r, np);
    c.value[v] = lum(back ? b : f);
    c.sigma[v] = lum(se);
  }
  return c;
}

}  // namespace

// Stage (--refine auto): rounds of splitting (adaptive_refine.h), each estimating its new vertices
// from the same photons: the kept segments of a one-pass, one-round run, or every pass of every
// round traced again (the same photons, bit for bit). A new vertex gets exactly what a solve on the refined mesh would give it:
// the same crossings (its free region is probed among all triangles of the refined mesh, its back
// side estimated when its mesh's is), summed in the order of its own buckets.
void refine_adaptively(const Scene& scene, const Options& o, const Tracer& tracer, Estimator& backend,
                       const std::vector<uint8_t>& mesh_two_sided, double segments_per_photon,
                       const MemoryPlan& plan, uint64_t rounds, Segments& segs,
                       VertexSums& sums, DiscSides& sides, double power, Solution& sol, const Logger& log) {
  Stats& st = sol.stats;
  SampleMesh& m = sol.mesh;
  const float r = float(st.radius);
  const size_t budget = std::min<size_t>(o.max_vertices ? o.max_vertices : kDefaultMaxVertices, max_sample_vertices(o));
  const double rays = std::min(1e15, segments_per_photon * double(ceil_div(o.photons, plan.passes)));
  const std::vector<float3> tri_n = scene.face_normals();
  const auto t0 = Clock::now();
  for (int round = 0; round < 64; ++round) {
    const size_t first = m.size();
    if (refine_round(m, refine_criterion(sums, sides, power, r, st.photons, budget)) == 0) break;
    std::vector<uint32_t> ids(m.size() - first);
    SampleMesh added;
    std::vector<uint8_t> two_sided(ids.size());
    for (size_t k = 0; k < ids.size(); ++k) {
      const uint32_t v = ids[k] = uint32_t(first + k);
      added.pos.push_back(m.pos[v]), added.nrm.push_back(m.nrm[v]);
      added.mesh.push_back(m.mesh[v]), added.material.push_back(m.material[v]);
      two_sided[k] = mesh_two_sided.empty() ? 0 : mesh_two_sided[m.mesh[v]];
    }
    sol.two_sided.insert(sol.two_sided.end(), two_sided.begin(), two_sided.end());
    DiscClips clips = o.crease_fix ? compute_disc_clips(tracer, m, r, float(o.crease_degrees), two_sided, &ids)
                                   : whole_discs(added, r, two_sided);
    st.clipped_vertices += clips.clipped();
    DiscEstimator est(backend, added, std::move(clips), tri_n, disc_setup(o, r, scene.radius, st.channels, size_t(rays)));
    VertexSums more(ids.size());
    PassCounters pc;
    const std::string label = "estimating round " + std::to_string(round + 1);
    if (plan.passes == 1 && rounds == 1) {
      est.add_pass(segs, more, pc, label, o.progress);
    } else {
      for (uint64_t k = 0; k < rounds; ++k)
        for (uint64_t pass = 0; pass < plan.passes; ++pass) {
          trace_pass(tracer, o, k, pass, plan.passes, segs);
          est.add_pass(segs, more, pc, pass_label(label.c_str(), k, rounds > 1, pass, plan.passes), o.progress);
        }
    }
    append_sums(sums, more);
    sides.append(est, o.moment_fit);
    ++st.refine_rounds;
    if (log) log("refinement round " + std::to_string(round + 1) + ": " + std::to_string(ids.size()) + " vertices added");
  }
  st.refined_vertices = m.size() - st.vertices;
  st.vertices = m.size();
  st.triangles = m.tris.size();
  st.refine_seconds = since(t0);
}

}  // namespace tpde
