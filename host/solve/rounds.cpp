// The passes of a solve's rounds: one pass's photons traced into segments (trace_pass), a round's
// passes traced then estimated into the sums, shared by ranks (run_passes), and the passes'
// counters into the statistics (count_passes). When the rounds stop is solve/rounds.h's RoundStop.
#include "solve/rounds.h"

#include <chrono>

#include "common/counts.h"
#include "common/progress.h"
#include "common/run_eta.h"

namespace tpde {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

bool ErrorFloor::holds(uint64_t photons, double floor, double target) {
  seen_.emplace_back(photons, floor);
  if (!(target > 0) || floor < target) return false;
  for (auto it = seen_.rbegin(); it != seen_.rend(); ++it)
    if (2 * it->first <= photons) return floor >= 0.85 * it->second;
  return false;  // no round of half the photons yet
}

std::string pass_label(const char* phase, uint64_t round, bool rounds, uint64_t pass, uint64_t passes) {
  std::string s = phase;
  if (rounds) s += " round " + std::to_string(round + 1);
  if (passes > 1) s += " " + std::to_string(pass + 1) + "/" + std::to_string(passes);
  return s;
}

// Stage: one pass's photons into `segs` (rounds.h).
TraceStats trace_pass(const Tracer& tracer, const Options& o, uint64_t round, uint64_t pass, uint64_t passes,
                      TracedPass& into, const LightGroups* groups, const char* phase) {
  const PhotonRange range = pass_photons(o.photons, pass, passes);
  TraceConfig tc;
  tc.indirect_only = o.direct == Direct::Rays;
  tc.seed = o.seed;
  tc.first_photon = round * o.photons + range.first;
  tc.count = range.count;
  tc.total_photons = power_unit(o.photons);
  tc.max_bounces = o.max_bounces;
  tc.sobol = o.sampler == Sampler::Sobol;
  tc.replicate = scrambled_passes(o) ? round * passes + pass : 0;
  into.segs.clear(), into.ends.clear();
  Progress prog(pass_label(phase, round, in_rounds(o), pass, passes), tc.count * (groups ? groups->size() : 1),
                {o.progress, o.monitor}, "photons");
  if (!groups) return tracer.trace(tc, into.segs, &prog);
  TraceStats total;
  tc.groups = groups;
  for (size_t g = 0; g < groups->size(); ++g) {
    tc.group = uint16_t(g);
    total += tracer.trace(tc, into.segs, &prog);
    into.ends.push_back(into.segs.size());
  }
  return total;
}

void estimate_pass(PassEstimator& est, const TracedPass& pass, VertexSums& sums, std::vector<VertexSums>* groups,
                   PassCounters& pc, const std::string& label, ProgressSink progress) {
  if (!groups || groups->empty())
    est.add_pass(pass.segs, sums, pc, label, progress);
  else
    est.add_pass_groups(pass.segs, pass.ends, sums, *groups, pc, label, progress);
}

// Stage: one round's passes, traced then estimated (rounds.h).
void run_passes(const Tracer& tracer, PassEstimator& est, const Options& o, uint64_t passes, uint64_t round,
                VertexSums& sums, std::vector<VertexSums>* groups, TracedPass& segs, PassCounters& pc, Solution& sol,
                RankSplit& split, const Logger& log) {
  Stats& st = sol.stats;
  for (uint64_t pass = 0; pass < passes; ++pass) {
    if (!split.runs(pass)) {
      if (split.closes_slot(pass, passes)) split.merge_slot(sums, groups, st, pc);
      continue;
    }
    const auto t0 = Clock::now();
    const TraceStats ts = trace_pass(tracer, o, round, pass, passes, segs, groups ? tracer.groups() : nullptr);
    st.trace_seconds += since(t0);
    st.photons += ts.photons, st.segments += ts.segments;
    st.capped_photons += ts.capped, st.escaped_segments += ts.escaped;
    st.local_segments += ts.local_segments, st.local_escaped_segments += ts.local_escaped;
    st.distant_photons += ts.distant_photons, st.distant_missed_photons += ts.distant_missed;
    st.second_hits_skipped += ts.convex_first_hits;
    if (round == 0 && pass == 0 && ts.local_photons > 0 && ts.lost == ts.local_photons)
      sol.warnings.push_back(
          "every photon left the scene on its first segment: do the emitters face away from all "
          "geometry? (Ke is emitted along the counter-clockwise normal)");
    const std::string label = pass_label("estimating", round, in_rounds(o), pass, passes);
    if (split.shared()) {
      VertexSums own(sums.size());
      std::vector<VertexSums> own_groups(groups ? groups->size() : 0, VertexSums(sums.size()));
      estimate_pass(est, segs, own, groups ? &own_groups : nullptr, pc, label, {o.progress, o.monitor});
      split.keep(pass, std::move(own), std::move(own_groups));
    } else {
      estimate_pass(est, segs, sums, groups, pc, label, {o.progress, o.monitor});
    }
    if (split.closes_slot(pass, passes)) split.merge_slot(sums, groups, st, pc);
    run_eta().pass_done(since(t0));
    if (log && passes > (scrambled_passes(o) ? o.replicates : 1))  // not the Sobol replicates alone
      log("pass " + std::to_string(pass + 1) + "/" + std::to_string(passes) + ": " + std::to_string(ts.segments) +
          " segments");
  }
  st.passes += passes;
}

// Stage: the counters of all passes, into the statistics.
void count_passes(const PassCounters& pc, const VertexSums& sums, Stats& st) {
  st.build_seconds += pc.build_seconds();
  st.bucket_seconds = pc.bucket_seconds;
  st.pair_seconds = pc.pair_seconds;
  st.estimate_seconds += pc.estimate_seconds;
  st.binned_rays = pc.binned_rays;
  st.dropped_copies = pc.dropped_copies;
  st.bucket_bytes = pc.bucket_bytes;
  st.patches_per_face = pc.patches_per_face;
  st.slabs = pc.slabs;
  st.cell_aspect = pc.cell_aspect;
  for (size_t v = 0; v < sums.size(); ++v) {
    st.hits += sums.front[v].hits + sums.back[v].hits;
    st.back_hits += sums.back[v].hits;
    st.candidates += sums.cand[v];
    st.boundary_corrected += sums.corrected[v];
  }
}

}  // namespace tpde
