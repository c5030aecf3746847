// The adaptive refinement (--refine auto, after the passes): rounds of splitting the sample mesh
// where neighbouring vertices' irradiance disagrees beyond their noise (update_criterion,
// scene/adaptive_refine.h), each round's new vertices estimated from the same photons as the
// others (refine_adaptively): the passes' segments kept for the rounds where the memory holds them,
// else traced again (PassSegments).
#include "solve/refinement.h"

#include "solve/back_sides.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>

#include "common/counts.h"
#include "common/process_memory.h"
#include "common/run_eta.h"
#include "common/vec.h"
#include "estimate/disc_estimator.h"
#include "scene/adaptive_refine.h"
#include "solve/rounds.h"

namespace tpde {
namespace {

std::atomic<bool> keeps_segments{true};  // set_refine_keeps_segments

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr uint64_t kDefaultMaxVertices = 500000;

// The buckets of a round, unless --patches or --slabs say otherwise: a round's discs are few (its
// new vertices) and every segment is binned again for them, so its cost is the binning. One slab
// stores one copy per segment where the solve's 8 store three or four; 5 patches per face edge
// keep the footprints narrow, so the pairing's mask drops most copies. On the measured scenes
// (docs/performance.md, Bucket parameters) 5 patches and 1 slab refine faster than the solve's 3
// and 8, than 5 and 5, or than 3 and 1. The crossings are the same whatever the buckets.
DiscSetup round_setup(const Options& o, float r, float scene_radius, int channels, double rays) {
  DiscSetup ds = disc_setup(o, r, scene_radius, channels, size_t(rays));
  if (o.slabs == 0) ds.buckets.slabs = 1;
  if (o.patches_per_face == 0) ds.buckets.patches_per_face = 5;
  return ds;
}

// The refinement's criterion from the current estimate (the discs' and, with --direct rays, the
// shadow rays'): per vertex the luminance of E on its lit side and its standard error (side_stderr, from the sums of
// squares of issue 15; the luminance of the channels' errors, which bounds the error of the luminance). Triangles are
// split where vertices disagree by more than 3 combined standard errors (noise alone: about 1 pair in 370), edges
// longer than 8 r always (light can change unseen inside them), edges up to r never (discs closer than r share most
// crossings); r is the mean radius of an edge's ends. Vertices estimated in an earlier round keep their values: only
// those from c.value.size() on are computed.
void update_criterion(RefineCriterion& c, const VertexSums& sums, const DiscSides& d, double power, uint64_t photons,
                      size_t budget, const DirectSides* direct) {
  c.radius = d.radius;  // edges measured in the radii of their ends
  c.min_edge = 1;
  if (direct) {
    // Shadow rays resolve the direct light's edges at any spacing (a vertex's value is its own,
    // not a disc's mean): below a radius, split down to a tenth of it where neighbours differ by
    // 10% (their noise alone would split smooth gradients to the floor).
    c.min_edge = 0.1f;
    c.relative = 0.1;
    c.relative_edge = 1.f;
  }
  c.coarse_edge = 8;
  c.max_vertices = budget;
  const size_t n = sums.size();
  const double np = double(std::max<uint64_t>(photons, 1));
  const size_t from = c.value.size();
  c.value.resize(n);
  c.sigma.resize(n);
  auto lum = [](const std::array<double, 3>& x) {
    return luminance(std::array<float, 3>{float(x[0]), float(x[1]), float(x[2])});
  };
  for (size_t v = from; v < n; ++v) {
    std::array<double, 3> f, b;
    vertex_irradiance(sums, d, v, power, f, b);
    if (direct)
      for (int k = 0; k < 3; ++k) f[k] += direct->e[v][k], b[k] += direct->e_back[v][k];
    const bool back = lum(b) > lum(f);
    std::array<double, 3> sf, sb;
    vertex_stderr(sums, d, v, power, np, sf, sb);
    std::array<double, 3> se = back ? sb : sf;
    if (direct)
      for (int k = 0; k < 3; ++k) se[k] = std::hypot(se[k], back ? direct->se_back[v][k] : direct->se[v][k]);
    c.value[v] = lum(back ? b : f);
    c.sigma[v] = lum(se);
  }
}

// The passes' segments as the refinement's rounds read them, slot s = round * passes + pass in the
// order the solve ran them. The first refinement round traces each slot once more (the same
// photons, bit for bit: trace_pass) and keeps it where it fits the memory budget beside what is
// resident and what a round needs (refine_room, refine_round_bytes); later rounds read the kept
// slots and trace the others again into `buf`. The slot the passes left in `buf` is kept without
// tracing. When a round needs more room than is left, kept slots are released, the last first;
// with too little room for any, every slot is traced again for every round.
class PassSegments {
 public:
  PassSegments(const Tracer& tracer, const Options& o, const MemoryPlan& plan, uint64_t rounds, TracedPass& buf,
               uint64_t held, size_t plan_vertices)
      : tracer_(tracer),
        o_(o),
        plan_(plan),
        buf_(buf),
        kept_(rounds * plan.passes),
        held_(rounds * plan.passes, 0),
        plan_vertices_(plan_vertices) {
    // Unplanned (passes no larger than the pilot): the held pass's size, with the pilot's margin.
    per_pass_ = plan.segments_per_pass ? plan.segments_per_pass : uint64_t(1.1 * double(buf.segs.size())) + 1024;
    keep_ = keeps_segments;
    if (keep_ && held < kept_.size() && !buf.segs.empty()) std::swap(kept_[held], buf), held_[held] = 1;
  }
  uint64_t slots() const { return kept_.size(); }
  uint64_t round_of(uint64_t slot) const { return slot / plan_.passes; }
  uint64_t pass_of(uint64_t slot) const { return slot % plan_.passes; }
  uint64_t traced() const { return traced_; }
  uint64_t kept() const {
    uint64_t n = 0;
    for (const uint8_t h : held_) n += h;
    return n;
  }

  // Before a round of `vertices` new vertices: releases kept slots until the round fits beside them,
  // but not the last one kept: a round reads every slot, and one it does not hold it traces into
  // the buffer, which takes as much memory (the first round's vertex count is a guess, so it may
  // release a slot that would have fitted, which it then traces again).
  // `reused`: bytes the rounds' shared buckets already hold, resident and part of what a round needs.
  void make_room(size_t vertices, uint64_t reused) {
    const uint64_t need = round_bytes(vertices, reused);
    for (size_t s = kept_.size(); s-- > 0 && kept() > 1 && refine_room(o_, plan_) < need;) drop(s);
    round_start_ = resident_bytes(), kept_in_round_ = 0;
  }

  // Slot `slot`'s segments for a round of `vertices` new vertices (after make_room): kept, or
  // traced (and kept when its records fit beside the round's needs).
  const TracedPass& get(uint64_t slot, size_t vertices, uint64_t reused) {
    if (held_[slot]) return kept_[slot];
    const uint64_t round_bytes = this->round_bytes(vertices, reused);
    const uint64_t record_bytes = per_pass_ * sizeof(Segment);
    // What the round's buckets already hold (resident since make_room, less the slots kept since)
    // is part of round_bytes, not beside it.
    auto room = [&] {
      const uint64_t now = resident_bytes(), before = round_start_ + kept_in_round_;
      const uint64_t grown = now > before ? now - before : 0;
      return refine_room(o_, plan_) + std::min(grown, round_bytes);
    };
    if (keep_ && room() >= record_bytes + round_bytes) {
      Segments().swap(buf_.segs);           // a buffer of earlier rounds, no longer needed
      kept_[slot].segs.reserve(per_pass_);  // address space only until written
      trace(slot, kept_[slot]);
      held_[slot] = 1;
      kept_in_round_ += kept_[slot].segs.size() * sizeof(Segment);
      return kept_[slot];
    }
    if (buf_.segs.capacity() == 0) {
      // A buffer is needed: make room for it, releasing kept slots, first those this round has
      // read (the last first), then those it has yet to read (each of those costs a trace now).
      for (size_t s = slot; s-- > 0 && room() < record_bytes + round_bytes;) drop(s);
      for (size_t s = kept_.size(); s-- > slot + 1 && room() < record_bytes + round_bytes;) drop(s);
      buf_.segs.reserve(per_pass_);
    }
    trace(slot, buf_);
    return buf_;
  }

  // Frees the kept slots (before the solution is built).
  void release() { std::vector<TracedPass>().swap(kept_), held_.assign(held_.size(), 0); }

 private:
  // What a round of `vertices` needs beyond what is resident: the plan's figure, less the shared
  // buckets' memory it reuses (their arrays grow by freeing first, never holding both).
  uint64_t round_bytes(size_t vertices, uint64_t reused) const {
    const uint64_t need = refine_round_bytes(o_, plan_, per_pass_, vertices, plan_vertices_);
    return need - std::min(need, reused);
  }

  void drop(size_t slot) { Segments().swap(kept_[slot].segs), kept_[slot].ends.clear(), held_[slot] = 0; }

  void trace(uint64_t slot, TracedPass& into) {
    trace_pass(tracer_, o_, round_of(slot), pass_of(slot), plan_.passes, into, tracer_.groups(), "tracing again");
    ++traced_;
  }

  const Tracer& tracer_;
  const Options& o_;
  const MemoryPlan& plan_;
  TracedPass& buf_;
  std::vector<TracedPass> kept_;
  std::vector<uint8_t> held_;  // per slot: kept_ holds its segments (a pass may have none)
  size_t plan_vertices_;
  bool keep_ = true;
  uint64_t per_pass_ = 0, traced_ = 0;
  uint64_t round_start_ = 0, kept_in_round_ = 0;  // resident at make_room, records kept since
};

}  // namespace

void set_refine_keeps_segments(bool keep) { keeps_segments = keep; }

// Stage (--refine auto): rounds of splitting (adaptive_refine.h), each estimating its new vertices
// from the same photons: every pass of every round, in the order the solve ran them, kept after
// the first refinement round where the memory holds them, else traced again (the same photons,
// bit for bit; PassSegments). A new vertex takes the mean radius of its edge's ends, and gets exactly
// the crossings a solve on the refined mesh at those radii would give it (its free region is probed
// among all triangles of the refined mesh, its back side chosen as the solve's), summed in the order
// of its own buckets; with --direct rays, a new vertex on an edge no longer than its radius takes
// its ends' disc light instead (the "given" sides of sides.h), and every new vertex its shadow rays.
void refine_adaptively(const Scene& scene, const Options& o, const Tracer& tracer, Estimator& backend, SolveState& s,
                       const ContactFinder* contacts, Solution& sol, const Logger& log) {
  const MemoryPlan& plan = s.plan;
  const uint64_t rounds = s.rounds;
  BucketStorage& storage = s.storage;
  VertexSums& sums = s.sums;
  std::vector<VertexSums>* groups = s.groups;
  DiscSides& sides = s.sides;
  const double power = s.power;
  const DirectLight* direct = s.direct;
  DirectSides& direct_sides = s.direct_sides;
  Stats& st = sol.stats;
  SampleMesh& m = sol.mesh;
  const float r = float(st.radius);  // the median: sizes the bucket cells
  const size_t cap = o.max_vertices ? o.max_vertices : kDefaultMaxVertices;
  const double rays = std::min(1e15, s.segments_per_photon * double(ceil_div(o.photons, plan.passes)));
  const std::vector<float3> tri_n = scene.face_normals();
  const auto t0 = Clock::now();
  PassSegments passes(tracer, o, plan, rounds, s.segs, s.held, m.size());
  // The passes are not traced again for crossings there are none of.
  const bool photons_carry = !discs_carry_nothing(scene, o);
  // `storage`: every round's buckets, their pages faulted in once (by the solve's passes), not per round.
  size_t added_last = m.size();  // before the first round, as many new vertices as there are: a guess
  RefineCriterion crit;
  bool cut_by_memory = false;  // the memory budget, not --max-vertices, left picked triangles whole
  run_eta().refinement_begins();
  for (int round = 0; round < 64; ++round) {
    check_cancel(o.monitor);
    const size_t first = m.size();
    passes.make_room(added_last,
                     storage.capacity_bytes());  // room for the round's new mesh and clips (as many as the last's)
    std::vector<std::array<uint32_t, 2>> parents;
    std::function<float(uint32_t, uint32_t)> at_contact;
    if (contacts) at_contact = [&](uint32_t a, uint32_t b) { return contacts->crossing(m, a, b); };
    // The vertex budget: the cap, and what the memory still holds as measured now.
    const size_t budget =
        std::min(cap, m.size() + refined_vertex_room(o, tracer.groups() ? tracer.groups()->size() : 0, m.size()));
    update_criterion(crit, sums, sides, power, st.photons, budget, direct ? &direct_sides : nullptr);
    bool cut_by_budget = false;
    const bool memory_bound = budget < cap;
    const size_t split = refine_round(m, crit, &parents, at_contact, &cut_by_budget);
    cut_by_memory = cut_by_memory || (cut_by_budget && memory_bound);
    if (split == 0) break;
    // The triangles left whole keep their corners' values, so they would not be picked again: the
    // next round scores only those with a new corner (unless the budget, not the score, left some).
    crit.scored_below = cut_by_budget ? 0 : uint32_t(first);
    if (contacts) {
      // The round's splits put vertices on the contacts their edges crossed; a vertex whose
      // triangles lie on both sides gets a copy per side. No further contact splits: with the
      // corners and lines of the solve's mesh, another pass on every round's edges would add many
      // vertices and much time for no gain.
      st.contact_vertices += separate_sides(m, first, &parents, *contacts);
    }
    const size_t n_new = m.size() - first;
    const std::vector<uint8_t> two_sided = back_sides(tracer, s.back_hits, m, first, s.back_radius);
    std::vector<float> radii(n_new);  // a new vertex's: the mean of its edge's ends'
    // With --direct rays, a new vertex on an edge no longer than its radius takes the mean of the
    // ends' disc light (given): their discs share most crossings, and the light after a bounce is
    // smooth at that scale. The others are estimated from the photons.
    std::vector<uint8_t> given(n_new, 0);
    // Nor across a contact: a vertex split onto one (or its copy behind it) has one end on each
    // side, and the mean of a lit and a hidden end is neither side's light.
    std::vector<uint8_t> crosses(n_new, 0);
    if (direct && contacts)
      tbb::parallel_for(size_t(0), n_new, [&](size_t k) {
        const uint32_t a = parents[k][0], b = parents[k][1];
        crosses[k] = a < first && b < first && contacts->crossing(m, a, b) >= 0.f;
      });
    std::vector<uint32_t> ids;  // the estimated ones
    std::vector<uint8_t> est_two_sided;
    std::vector<float> est_radii;
    SampleMesh added;
    for (size_t k = 0; k < n_new; ++k) {
      const uint32_t a = parents[k][0], b = parents[k][1], v = uint32_t(first + k);
      // An end may be new too (a contact split of an edge this round made): its radius is known
      // by then, since ends precede their splits.
      auto radius_of = [&](uint32_t x) { return x < first ? sides.radius[x] : radii[x - first]; };
      radii[k] = 0.5f * (radius_of(a) + radius_of(b));
      // A back side its ends do not both have would be made up: such a vertex is estimated, and
      // so is one whose ends are not both estimated yet.
      const bool old_ends = a < first && b < first;
      const bool backs_agree = !two_sided[k] || (old_ends && sol.two_sided[a] && sol.two_sided[b]);
      given[k] = direct && old_ends && backs_agree && !crosses[k] && length(m.pos[a] - m.pos[b]) <= radii[k];
      if (given[k]) continue;
      ids.push_back(v), est_two_sided.push_back(two_sided[k]), est_radii.push_back(radii[k]);
      added.pos.push_back(m.pos[v]), added.nrm.push_back(m.nrm[v]);
      added.mesh.push_back(m.mesh[v]), added.material.push_back(m.material[v]);
    }
    sol.two_sided.insert(sol.two_sided.end(), two_sided.begin(), two_sided.end());
    if (direct) {
      const auto t_direct = Clock::now();
      direct_sides.append(direct->estimate(m, first, two_sided, {false, o.monitor}));
      st.direct_seconds += since(t_direct);
    }
    VertexSums more(n_new);
    const size_t ng = groups ? groups->size() : 0;
    std::vector<VertexSums> more_groups(ng, VertexSums(n_new));
    DiscSides round_sides;
    round_sides.radius = radii;
    round_sides.area.assign(n_new, 1.f), round_sides.area_back.assign(n_new, 1.f);
    if (!ids.empty()) {
      DiscClips clips = o.crease_fix
                            ? compute_disc_clips(tracer, m, est_radii, float(o.crease_degrees), est_two_sided, &ids)
                            : whole_discs(added, est_radii, est_two_sided);
      st.clipped_vertices += clips.clipped();
      DiscEstimator est(backend, added, std::move(clips), tri_n, round_setup(o, r, scene.radius, st.channels, rays),
                        &storage);
      VertexSums part(ids.size());
      std::vector<VertexSums> part_groups(ng, VertexSums(ids.size()));
      PassCounters pc;
      const std::string label = "estimating refinement " + std::to_string(round + 1);
      passes.make_room(ids.size(), storage.capacity_bytes());
      added_last = ids.size();
      for (uint64_t slot = 0; photons_carry && slot < passes.slots(); ++slot) {
        const TracedPass& slot_segs = passes.get(slot, ids.size(), storage.capacity_bytes());
        const std::string pass_name = passes.slots() == 1 ? label
                                                          : pass_label(label.c_str(), passes.round_of(slot), rounds > 1,
                                                                       passes.pass_of(slot), plan.passes);
        estimate_pass(est, slot_segs, part, groups ? &part_groups : nullptr, pc, pass_name, {o.progress, o.monitor});
      }
      DiscSides est_sides;
      est_sides.append(est, o.moment_fit);
      if (!est_sides.fit.empty()) round_sides.fit.assign(n_new, {0, 0, 0}), round_sides.fit_back = round_sides.fit;
      for (size_t j = 0; j < ids.size(); ++j) {
        const size_t k = ids[j] - first;
        more.set_vertex(k, part, j);
        for (size_t g = 0; g < ng; ++g) more_groups[g].set_vertex(k, part_groups[g], j);
        round_sides.area[k] = est_sides.area[j], round_sides.area_back[k] = est_sides.area_back[j];
        if (!est_sides.fit.empty())
          round_sides.fit[k] = est_sides.fit[j], round_sides.fit_back[k] = est_sides.fit_back[j];
      }
    }
    if (direct) {
      round_sides.given = given;
      for (auto* q :
           {&round_sides.given_e, &round_sides.given_e_back, &round_sides.given_se, &round_sides.given_se_back})
        q->assign(n_new, {0, 0, 0});
      round_sides.given_from.assign(n_new, {0, 0});
      round_sides.given_w.assign(n_new, {0, 0, 0, 0});
      const double np = double(std::max<uint64_t>(st.photons, 1));
      // An end that no light reaches (under a box, inside a wall: dark on both its direct and disc
      // light) tells nothing of a new vertex that the shadow rays see lit: it takes the other's.
      auto dark = [&](uint32_t p, bool back) {
        std::array<double, 3> f, b;
        vertex_irradiance(sums, sides, p, power, f, b);
        const auto& e = back ? b : f;
        const auto& d = back ? direct_sides.e_back[p] : direct_sides.e[p];
        return luminance(std::array<double, 3>{e[0] + d[0], e[1] + d[1], e[2] + d[2]});
      };
      for (size_t k = 0; k < n_new; ++k) {
        if (!given[k]) continue;
        const size_t v = first + k;
        for (int side = 0; side < (two_sided[k] ? 2 : 1); ++side) {
          const bool lit = luminance(side ? direct_sides.e_back[v] : direct_sides.e[v]) > 0;
          const double la = dark(parents[k][0], side), lb = dark(parents[k][1], side);
          double wa = 0.5, wb = 0.5;
          if (lit && la <= 0.02 * lb) wa = 0, wb = 1;
          if (lit && lb <= 0.02 * la) wa = 1, wb = 0;
          round_sides.given_from[k] = parents[k];
          round_sides.given_w[k][size_t(2 * side)] = float(wa),
                                            round_sides.given_w[k][size_t(2 * side + 1)] = float(wb);
          for (int j = 0; j < 2; ++j) {
            const uint32_t p = parents[k][size_t(j)];
            const double w = j ? wb : wa;
            std::array<double, 3> f, b, sf, sb;
            vertex_irradiance(sums, sides, p, power, f, b);
            vertex_stderr(sums, sides, p, power, np, sf, sb);
            auto& e = side ? round_sides.given_e_back[k] : round_sides.given_e[k];
            auto& se = side ? round_sides.given_se_back[k] : round_sides.given_se[k];
            for (int c = 0; c < 3; ++c) e[c] += w * (side ? b : f)[c], se[c] += w * (side ? sb : sf)[c];
          }
        }
      }
    }
    sums.append(more);
    for (size_t g = 0; g < ng; ++g) (*groups)[g].append(more_groups[g]);
    sides.append(round_sides);
    ++st.refine_rounds;
    run_eta().round_done(n_new);
    if (log) log("refinement round " + std::to_string(round + 1) + ": " + std::to_string(n_new) + " vertices added");
    // Rounds by cost: each rereads every segment and rescans the mesh, so one that added under a
    // thousandth of the mesh (the last few splits at a handful of shadow edges) is the last.
    if (n_new < m.size() / 1000) break;
  }
  // A refinement the memory cut short says so: the mesh is then coarser where the light changes.
  if (cut_by_memory)
    sol.warnings.push_back(
        st.refine_rounds == 0
            ? "--refine auto split nothing: the memory budget has no room for new vertices beside the solve's; a "
              "larger --memory would let it refine the mesh where the light changes"
            : "the memory budget stopped --refine auto after " + std::to_string(st.refine_rounds) + " round" +
                  (st.refine_rounds == 1 ? "" : "s") + " (" + std::to_string(m.size() - st.vertices) +
                  " vertices added) where the light still changes; a larger --memory would refine further");
  st.refine_traced_passes = passes.traced();
  st.refine_kept_passes = passes.kept();
  passes.release();
  st.refined_vertices = m.size() - st.vertices;
  st.vertices = m.size();
  st.triangles = m.tris.size();
  st.refine_seconds = since(t0);
}

}  // namespace tpde
