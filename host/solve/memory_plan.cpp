// Pass planning for the memory budget (memory_plan.h). Byte counts per element are the sizes of
// the arrays named beside them; the two measured figures are marked as such.
#include "solve/memory_plan.h"
#include "solve/rounds.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <tpde/options.h>

#include "common/counts.h"
#include "common/process_memory.h"
#include "estimate/disc_estimator.h"

namespace tpde {
namespace {

constexpr double kPilotMargin = 1.1;  // the pilot is a sample (up to 65,536 photons): 10% more segments and copies
constexpr uint64_t kLeastPhotonsPerPass = 1024;
// Without --memory the passes are planned to keep the run within 1 GiB where the scene, its
// outputs and a pass of kLeastPhotonsPerPass fit in it (else within the machine's memory): the
// passes reuse their buffers, so more of them cost little (docs/performance.md, Memory), and a
// run of many photons does not hold all its segments at once (issue 19).
constexpr uint64_t kDefaultTarget = uint64_t(1) << 30;
// More passes than this are never chosen without --memory or --passes: a run that would need them
// (2^64 photons) is refused rather than left to run for years.
constexpr uint64_t kMostAutomaticPasses = uint64_t(1) << 16;

// Per sample vertex while the passes run: VertexSums (two SideSums, each 3 doubles of sums, 3 of
// squares, 3 of squared pass sums, 6 of their two first moments and a counter, then 2 counters: 272)
// and the back end's output (eight float4 and 4 counters: 144); on OpenCL also the chunk's copy of
// it (144), the device's output buffers (144) and copies of the vertex inputs (two float4, a uint4:
// 48). With the crease correction, the fit rows of both sides (48).
constexpr uint64_t kPassBytesPerVertex = 272 + 144 + 48, kClBytesPerVertex = 144 + 144 + 48;
static_assert(2 * sizeof(SideSums) + 2 * sizeof(uint64_t) == 272, "VertexSums' bytes per vertex, above");
// In rounds (--target-error, --time-limit), the irradiance and its standard error of both sides
// (4 x 24), computed after each round for the error reached.
constexpr uint64_t kRoundBytesPerVertex = 96;
// Per sample vertex after the solve: the Solution's irradiance, radiosity, standard error, hits and
// disc area on both sides (2 x (24 + 24 + 24 + 8 + 4)) and the two-sided flag, then the PLY's or
// the render's exposure arrays (2 x 24 + 8), and for the render the Embree vertex buffer (12).
constexpr uint64_t kSolutionBytesPerVertex = 169, kOutputBytesPerVertex = 56, kRenderBytesPerVertex = 12;
// The renderer's Embree scene per triangle, buffers included: measured 105-151 bytes at its
// peak during the build on meshes of 10^3 to 2 10^6 triangles (Embree 3.13's memory monitor).
constexpr uint64_t kRenderBytesPerTriangle = 160;
// Light groups, per sample vertex: while the passes run, each group's VertexSums (272), its shadow
// rays' sums of both sides (2 x 6 doubles: 96) and the back end's output of its sums (2 sides x
// (16 floats + a counter): 136; on OpenCL also the chunk's copy and the device's buffer, 2 x 136),
// and the shadow rays' total squares (48) with, for the photon map, a pass's two group scratch
// sums (2 x 272); after them, each group's solution arrays (6 x 24), and while each is made a
// scratch solution, its shadow rays and disc sides and the vertex rings: measured 570 on the
// furnished room (600).
constexpr uint64_t kGroupPassBytes = 272 + 96 + 3 * 136, kGroupPassFixedBytes = 2 * 272 + 48;
constexpr uint64_t kGroupAfterBytes = 144, kGroupAfterFixedBytes = 600;
uint64_t group_pass_bytes(size_t groups) { return groups ? kGroupPassFixedBytes + kGroupPassBytes * groups : 0; }
uint64_t group_after_bytes(size_t groups) { return groups ? kGroupAfterFixedBytes + kGroupAfterBytes * groups : 0; }
// --sh, per sample vertex: the direction sums of both sides (2 x 72) and the shadow rays' (2 x 72),
// with either the back end's output of them (6 float4: 96) while the passes run, or the solution's
// coefficients (2 x 96) and the discs' part of them (2 x 72) while they are made; on OpenCL also the
// chunk's copy and the device's buffer (2 x 96). After the solve, the coefficients (2 x 96).
constexpr uint64_t kShPassBytes = 144 + 144 + 336, kShClBytes = 192, kShAfterBytes = 192;
uint64_t sh_pass_bytes(const Options& o, bool opencl) { return o.sh ? kShPassBytes + (opencl ? kShClBytes : 0) : 0; }
uint64_t sh_after_bytes(const Options& o) { return o.sh ? kShAfterBytes : 0; }
// Per segment: the record (52) and the bucket build's scratch (first copy, patch, slab: 12).
constexpr uint64_t kBytesPerSegment = 52 + 12;
// Per copy binned, stored or not: the build's scratch (segment, cell: 8).
constexpr uint64_t kBytesPerBinnedCopy = 8;
// Per stored copy: origin, direction, t1, t2 (8 floats: 32), first-hit mesh and origin triangle
// (8), the power channels (4 each), and the sort's scratch (segment and cell by sub-patch, slot: 12).
constexpr uint64_t kBytesPerStoredCopy = 32 + 8 + 12;
// Per cell of the frames: its start in the cell table (4); OpenCL chunks copy it (4).
constexpr uint64_t kBytesPerCell = 4, kClBytesPerCell = 4;
// Per sub-patch: the patch record (96), copied into each pass's buckets.
constexpr uint64_t kBytesPerSubpatch = 96;
// Per tile entry: the pass's copy of those whose cells hold rays (16).
constexpr uint64_t kBytesPerEntry = 16;
// Slack for what no array accounts for: allocator rounding and the last, partial huge page of a
// few large arrays. With it the peaks stay at 50-80% of budgets of 60 MB to 1 GB
// (docs/performance.md, Memory, which also names the pilot's margins).
constexpr uint64_t kSlackBytes = uint64_t(8) << 20;
// Worst case per sample vertex over the whole run (max_sample_vertices): the mesh and its share
// of triangles (32 + 24), the refinement's edge map (64), tiles (52), clips (8) and, with the
// crease correction, the free radii of both sides twice over while they are gathered (2 x (2 x 256
// and a vector, 24), if every disc were clipped), the passes' arrays (kPassBytesPerVertex, and on
// OpenCL kClBytesPerVertex), the rounds' irradiance (kRoundBytesPerVertex), the solution
// (kSolutionBytesPerVertex) and the PLY's arrays (56), or the render's (68) with two triangles of
// its Embree scene (2 x 160).
uint64_t worst_bytes_per_sample_vertex(const Options& o) {
  return 56 + 64 + 52 + 8 + (o.crease_fix ? 2 * 536 : 0) + kPassBytesPerVertex + kClBytesPerVertex +
         (in_rounds(o) ? kRoundBytesPerVertex : 0) + kSolutionBytesPerVertex + (o.image_pixels ? 68 + 320 : 56) +
         sh_pass_bytes(o, true) + sh_after_bytes(o);
}

std::string mb(double bytes) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g MB", bytes / 1e6);
  return b;
}

// What passes of the pilot's shape cost.
struct PassShape {
  double segments_per_photon = 0, binned_per_segment = 0, stored_per_segment = 0;
  uint64_t per_pass_fixed = 0;  // the cell table, sub-patches, tile entries, the tracer's blocks in flight
  uint64_t tracer_bytes = 0;    // the last of those
  const PlanInputs* in = nullptr;
  int channels = 3;

  // Bytes a pass of `photons` photons holds beside what is resident before it.
  double bytes(double photons) const {
    const double segments = segments_per_photon * photons;
    if (!in->disc) return double(per_pass_fixed) + segments * (kBytesPerSegment + 48);  // photon map
    return double(per_pass_fixed) +
           segments * (kBytesPerSegment + binned_per_segment * kBytesPerBinnedCopy +
                       stored_per_segment * (kBytesPerStoredCopy + 4 * channels + (in->groups ? 4 : 0)));
  }
};

PassShape pass_shape(const Options& o, const PlanInputs& in) {
  PassShape sh;
  sh.in = &in;
  const Segments& pilot = *in.pilot;
  sh.segments_per_photon = kPilotMargin * double(pilot.size()) / double(std::max<uint64_t>(in.pilot_photons, 1));
  // The tracer keeps up to 4 blocks of 4096 photons per thread in flight, each reserved for 3
  // segments per photon and grown by doubling (tracer.cpp).
  const double block_segments = 4096 * std::max(3.0, 2 * sh.segments_per_photon);
  sh.tracer_bytes = uint64_t(4 * tbb::this_task_arena::max_concurrency() * block_segments * sizeof(Segment));
  sh.per_pass_fixed = sh.tracer_bytes;
  if (!in.disc) {  // the photon map: the impacts (36) and its kd-tree (about 12) per segment
    sh.per_pass_fixed += in.vertices * 32;
    return sh;
  }
  // The pilot bucketed into the estimator's frames, as the passes will be: copies per segment.
  const DiscEstimator::CopyCounts c = in.disc->count_copies(pilot);
  const double n = std::max<double>(double(pilot.size()), 1.0);
  sh.binned_per_segment = kPilotMargin * double(c.binned) / n;
  sh.stored_per_segment = kPilotMargin * double(c.stored) / n;
  sh.channels = in.disc->setup().buckets.channels;
  const BucketFrames& f = in.disc->frames();
  sh.per_pass_fixed += uint64_t(f.cells) * (kBytesPerCell + (in.opencl ? kClBytesPerCell : 0)) +
                       f.patches.size() * kBytesPerSubpatch + in.disc->tiles().all_entries.size() * kBytesPerEntry;
  (void)o;
  return sh;
}

}  // namespace

void check_texture_room(const Options& o, uint64_t pyramid_bytes) {
  if (!o.memory || !pyramid_bytes) return;
  const uint64_t need = resident_bytes() + kSlackBytes + pyramid_bytes;
  if (need <= o.memory) return;
  char b[320];
  std::snprintf(b, sizeof b,
                "--memory %.0f MB cannot hold the textures' mip pyramids (%.0f MB, for the vertices' reflectance after "
                "the passes) beside the %.0f MB already held: it needs at least %.0f MB",
                double(o.memory) / 1e6, double(pyramid_bytes) / 1e6, double(resident_bytes()) / 1e6,
                double(need) / 1e6);
  throw std::runtime_error(b);
}

uint64_t sample_memory_budget(const Options& o) {
  if (o.memory) return o.memory;
  const uint64_t target = std::min(kDefaultTarget, physical_memory_bytes());
  return resident_bytes() + kSlackBytes < target ? target : physical_memory_bytes();
}

uint64_t sample_vertex_bytes(const Options& o) { return worst_bytes_per_sample_vertex(o); }

// Per vertex a refinement round adds, measured: Sponza's peak grew by 43 MB for the 76 k vertices
// the refinement added at --max-edge 1 (570 bytes each: its mesh, sums, sides, shadow-ray sums and
// outputs, and the round's clips and buckets); the furnished room's by about as much. Twice that
// for what the scenes do not show (a render's arrays, a round of many estimated vertices).
constexpr uint64_t kRefinedVertexBytes = 1200;

size_t refined_vertex_room(const Options& o, size_t groups, size_t vertices) {
  const uint64_t budget = sample_memory_budget(o);
  // With groups, what every vertex so far will need once the groups' solutions are made.
  const uint64_t used = resident_bytes() + kSlackBytes + uint64_t(vertices) * group_after_bytes(groups);
  const uint64_t per = kRefinedVertexBytes + group_pass_bytes(groups) + group_after_bytes(groups) +
                       sh_pass_bytes(o, true) + sh_after_bytes(o);
  return budget > used ? size_t((budget - used) / per) : 0;
}

size_t max_sample_vertices(const Options& o) {
  const uint64_t budget = sample_memory_budget(o);
  const uint64_t used = resident_bytes() + kSlackBytes;
  return budget > used ? size_t((budget - used) / worst_bytes_per_sample_vertex(o)) : 0;
}

uint64_t refine_room(const Options& o, const MemoryPlan& plan) {
  // An unplanned run (passes no larger than the pilot) is held to the budget it would have had.
  const uint64_t budget = plan.budget ? plan.budget
                          : o.memory  ? o.memory
                                      : std::min(kDefaultTarget, physical_memory_bytes());
  const uint64_t used = resident_bytes() + kSlackBytes;
  return budget > used ? budget - used : 0;
}

uint64_t refine_round_bytes(const Options& o, const MemoryPlan& plan, uint64_t segments, size_t vertices,
                            size_t plan_vertices) {
  // Unmeasured copies (an unplanned run of small passes): taken as 8 of each per segment.
  const double binned = plan.binned_per_segment > 0 ? plan.binned_per_segment : 8.0;
  const double stored = plan.stored_per_segment > 0 ? plan.stored_per_segment : 8.0;
  // The new vertices' discs store about their share of the passes' copies: twice it, at most all.
  const double share = std::min(1.0, 2.0 * double(vertices) / double(std::max<size_t>(plan_vertices, 1)));
  const double per_segment = double(kBytesPerSegment - sizeof(Segment)) + binned * kBytesPerBinnedCopy +
                             share * stored * (kBytesPerStoredCopy + 4 * 3 + (o.groups.empty() ? 0 : 4));
  // The tracer's blocks, while a pass is traced: unplanned, as for 4 segments per photon on 16 threads.
  const uint64_t tracer = plan.tracer_bytes ? plan.tracer_bytes : uint64_t(4 * 16 * 4096 * 8) * sizeof(Segment);
  return uint64_t(double(segments) * per_segment) + uint64_t(vertices) * worst_bytes_per_sample_vertex(o) + tracer;
}

namespace {

uint64_t least_passes_beside(const Options& o, double segments_per_photon, uint64_t resident_now) {
  const double per_photon = kPilotMargin * segments_per_photon * double(kBytesPerSegment);
  const double resident = double(resident_now + kSlackBytes);
  uint64_t budget = o.memory ? o.memory : std::min(kDefaultTarget, physical_memory_bytes());
  if (!o.memory && double(budget) - resident <= per_photon * double(kLeastPhotonsPerPass))
    budget = physical_memory_bytes();
  const double room = double(budget) - resident;
  if (room <= per_photon) return o.passes;                           // plan_memory says what is too small
  const double most = std::max(1.0, std::floor(room / per_photon));  // photons per pass
  const uint64_t passes = std::max(o.passes, uint64_t(std::min(1e19, std::ceil(double(o.photons) / most))));
  const uint64_t per_pass = ceil_div(o.photons, o.passes);
  if (!o.memory && passes > o.passes && passes > kMostAutomaticPasses)
    throw std::runtime_error("one pass of " + std::to_string(per_pass) + " photons needs more than " +
                             mb(double(per_pass) * per_photon) + " for its segments alone; within " +
                             mb(double(budget)) + " that takes " + std::to_string(passes) +
                             " passes, more than are chosen without --passes or --memory");
  return passes;
}

}  // namespace

uint64_t least_passes(const Options& o, double segments_per_photon) {
  return least_passes_beside(o, segments_per_photon, resident_bytes());
}

uint64_t frame_passes(const Options& o, double segments_per_photon) {
  return least_passes_beside(o, segments_per_photon, 0);
}

MemoryPlan plan_memory(const Options& o, const PlanInputs& in) {
  MemoryPlan plan;
  if (!o.memory && ceil_div(o.photons, o.passes) <= in.pilot_photons) {  // no larger than the pilot: run it as it is
    plan.passes = o.passes;
    return plan;
  }
  const uint64_t base = resident_bytes() + kSlackBytes;
  const PassShape sh = pass_shape(o, in);
  const double during = double(in.vertices * (kPassBytesPerVertex + (in.opencl ? kClBytesPerVertex : 0) +
                                              (in_rounds(o) ? kRoundBytesPerVertex : 0) + group_pass_bytes(in.groups) +
                                              sh_pass_bytes(o, in.opencl)));
  const double after =
      double(in.vertices *
             (kSolutionBytesPerVertex + kOutputBytesPerVertex + group_after_bytes(in.groups) + sh_after_bytes(o))) +
      (o.image_pixels ? o.image_bytes_per_pixel * double(o.image_pixels) + double(in.vertices * kRenderBytesPerVertex) +
                            double(in.triangles) * kRenderBytesPerTriangle
                      : 0.0);
  auto need = [&](double photons_per_pass) {
    return double(base) + std::max(during + sh.bytes(photons_per_pass), after);
  };
  const double least = need(double(std::min(o.photons, kLeastPhotonsPerPass)));
  plan.least_bytes = uint64_t(least);
  // The budget: --memory, else 1 GiB where the scene fits in it with room for passes, else the machine.
  plan.budget = o.memory ? o.memory : std::min(kDefaultTarget, physical_memory_bytes());
  if (!o.memory && (least > double(plan.budget) || double(base) + after > double(plan.budget)))
    plan.budget = physical_memory_bytes();
  const std::string what =
      o.memory ? "the memory budget of " + mb(double(o.memory)) : "this machine's " + mb(double(plan.budget));
  const uint64_t peak = peak_resident_bytes();
  if (o.memory && peak > o.memory)
    throw std::runtime_error(what + " is too small: loading the scene and setting up already took " + mb(double(peak)));
  if (double(base) + after > double(plan.budget))
    throw std::runtime_error(what + " cannot hold the outputs: the solution of " + std::to_string(in.vertices) +
                             " vertices" + (o.image_pixels ? " and the image" : std::string()) + " need about " +
                             mb(double(base) + after));
  if (least > double(plan.budget))
    throw std::runtime_error(what + " is too small for this scene: it needs " + mb(least) + " or more");
  // The most photons a pass may have (need grows with them): bisection.
  uint64_t lo = std::min(o.photons, kLeastPhotonsPerPass), hi = o.photons;
  while (lo < hi) {
    const uint64_t mid = lo + (hi - lo + 1) / 2;
    if (need(double(mid)) <= double(plan.budget))
      lo = mid;
    else
      hi = mid - 1;
  }
  plan.passes = std::max(o.passes, ceil_div(o.photons, lo));
  if (!o.memory && plan.passes > o.passes && plan.passes > kMostAutomaticPasses) {
    const uint64_t per_pass = ceil_div(o.photons, o.passes);
    throw std::runtime_error("one pass of " + std::to_string(per_pass) + " photons needs about " +
                             mb(need(double(per_pass))) + "; within " + mb(double(plan.budget)) + " that takes " +
                             std::to_string(plan.passes) +
                             " passes, more than are chosen without --passes or --memory");
  }
  plan.segments_per_pass = uint64_t(sh.segments_per_photon * double(ceil_div(o.photons, plan.passes))) + 1024;
  plan.binned_per_segment = sh.binned_per_segment, plan.stored_per_segment = sh.stored_per_segment;
  plan.tracer_bytes = sh.tracer_bytes;
  return plan;
}

}  // namespace tpde
