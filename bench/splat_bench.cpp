// tpde-bench-splat: the comparator of issue 19 ("build + estimate no slower than a plain Embree BVH
// over the discs"), kept in the repository so that the claim can be re-measured. It traces a
// scene's photons with the pipeline's own Tracer (same seed, sampler and bounce cap as tpde-cl's
// defaults, in passes like the pipeline's), builds an Embree 3 scene of oriented discs (one per
// sample vertex: its position, radius r and normal) and casts every segment through it from its
// origin to its first hit. An intersection filter records each disc the segment crosses and
// rejects it, so that traversal goes on to find them all: the segment's power goes to that
// vertex's front or back sum (by the sign of dot(d, n)). Times the BVH build and the queries.
//
// A crossing is counted with tpde's plane tolerance (kernels/disc_math.h): the origin more than
// eps from the disc plane on the side the segment comes from, the first hit no more than eps past
// it (a photon landing on the vertex's own surface crosses its disc at t = t1 up to rounding, and
// one leaving that surface crosses it at t = 0). The ray runs to t1 + 64 eps so that such landings
// reach the filter (at grazing incidence, |d.n| < 1/64, a landing just past a disc's plane can lie
// beyond that and is missed: a slight undercount of fronts); every disc Embree reports is also
// counted raw. Both counts are printed, and
// the crossings on the sides tpde estimates (every front; the back where the pilot finds the mesh
// hit from behind), the count to hold against tpde-cl's `hits`.
//
// This counts raw crossings only: no crease clipping, no boundary or concave correction, no
// two-hit concave rule, so it is a lower bound on a full splat estimator's work. bench/splat.sh
// runs it on the throughput room next to tpde-cl's own CPU estimate of the same photons.
#include <embree3/rtcore.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>

#include <tpde/load.h>
#include <tpde/options.h>
#include <tpde/sample_mesh.h>

#include "common/counts.h"
#include "common/vec.h"
#include "disc_math.h"
#include "estimate/disc_estimator.h"
#include "solve/back_sides.h"
#include "trace/embree_ray.h"
#include "trace/tracer.h"

using namespace tpde;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// One thread's sums, per vertex, and its counts.
struct Accum {
  std::vector<std::array<double, 3>> front, back;
  std::vector<uint32_t> hits_front, hits_back;
  uint64_t embree_hits = 0;  // every disc Embree reported in [0, t1 + 64 eps]
  explicit Accum(size_t n) : front(n, {0, 0, 0}), back(n, {0, 0, 0}), hits_front(n, 0), hits_back(n, 0) {}
};

// The discs, as the filter reads them.
struct Discs {
  const std::vector<float3>* pos;
  const std::vector<float3>* nrm;
  std::vector<float> eps;  // per vertex: tpde's plane tolerance
};

// The intersect context the filter finds its segment and its thread's sums in.
struct SplatContext {
  RTCIntersectContext ctx;
  const Discs* discs;
  const Segment* seg;
  Accum* acc;
};

void splat_filter(const RTCFilterFunctionNArguments* args) {
  args->valid[0] = 0;  // never accept: traversal goes on to every disc along the segment
  auto* c = reinterpret_cast<SplatContext*>(const_cast<RTCIntersectContext*>(args->context));
  const uint32_t v = reinterpret_cast<const RTCHit*>(args->hit)->primID;
  Accum& a = *c->acc;
  ++a.embree_hits;
  const Segment& g = *c->seg;
  const float3 p = (*c->discs->pos)[v], n = (*c->discs->nrm)[v], d{g.d[0], g.d[1], g.d[2]};
  const float eps = c->discs->eps[v];
  const float dn = dot(d, n), sgn = dn < 0.f ? 1.f : -1.f;  // 1: the segment arrives at the front
  const float so = sgn * dot(float3{g.o[0] - p.x, g.o[1] - p.y, g.o[2] - p.z}, n), dns = sgn * dn;
  if (!(so > eps) || so + g.t1 * dns > eps) return;  // leaves the disc's plane, or ends short of it
  if (sgn > 0) {
    ++a.hits_front[v];
    for (int k = 0; k < 3; ++k) a.front[v][k] += g.w[k];
  } else {
    ++a.hits_back[v];
    for (int k = 0; k < 3; ++k) a.back[v][k] += g.w[k];
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"A plain Embree BVH over the discs, queried with every segment (issue 19)", "tpde-bench-splat"};
  std::string scene_path, json_path;
  uint64_t photons = 4500000, per_pass = 1500000;
  float radius = 0.2f;
  app.add_option("scene", scene_path)->required();
  app.add_option("--photons", photons)->capture_default_str();
  app.add_option("--radius", radius)->capture_default_str();
  app.add_option("--pass-photons", per_pass, "photons traced and splatted at a time")->capture_default_str();
  app.add_option("--json", json_path, "also write the figures here (bench/splat.sh reads them)");
  CLI11_PARSE(app, argc, argv);

  const Options o;  // tpde-cl's defaults: seed, sampler, bounce cap, crease angle
  LoadResult lr = load_obj(scene_path);
  const Scene& s = lr.scene;
  const SampleMesh m = build_sample_mesh(s, float(o.crease_degrees));
  Tracer tracer(s);
  tracer.set_skip_convex_second_hits(o.skip_convex_second_hits);

  // The sides tpde estimates: every front, and the back of a vertex near which the pilot (the run's
  // first 65,536 photons, solve.cpp) hits its mesh from behind (back_sides.h). The splat counts
  // both sides everywhere.
  std::vector<uint8_t> two_sided(m.size(), 0);
  {
    TraceConfig pc;
    pc.seed = o.seed;
    pc.count = std::min<uint64_t>(photons, 65536);
    pc.total_photons = power_unit(photons);
    pc.max_bounces = o.max_bounces;
    pc.sobol = o.sampler == Sampler::Sobol;
    pc.count_back_hits = !o.one_sided;
    Segments pilot;
    const TraceStats ts = tracer.trace(pc, pilot);
    if (!o.one_sided) two_sided = back_sides(tracer, ts.back_hits, m, 0, radius);
  }

  if (m.size() == 0) {
    std::fprintf(stderr, "no sample vertices: nothing to splat\n");
    return 1;
  }
  Discs discs{&m.pos, &m.nrm, {}};
  for (const float3& p : m.pos) discs.eps.push_back(dev::tp_plane_tolerance(plane_tolerance(radius), p));
  const float eps_max = *std::max_element(discs.eps.begin(), discs.eps.end());

  RTCDevice dev = rtcNewDevice(nullptr);
  if (!dev) {
    std::fprintf(stderr, "Embree: no device\n");
    return 1;
  }
  if (!rtcGetDeviceProperty(dev, RTC_DEVICE_PROPERTY_POINT_GEOMETRY_SUPPORTED) ||
      !rtcGetDeviceProperty(dev, RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED)) {
    std::fprintf(stderr, "tpde-bench-splat: this Embree has no point geometry or no filter functions\n");
    return 1;
  }
  auto t0 = Clock::now();
  RTCScene rs = rtcNewScene(dev);
  rtcSetSceneBuildQuality(rs, RTC_BUILD_QUALITY_HIGH);  // as the Tracer's triangles: the queries dominate
  RTCGeometry geo = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_ORIENTED_DISC_POINT);
  auto* vb = static_cast<float*>(
      rtcSetNewGeometryBuffer(geo, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), m.size()));
  auto* nb = static_cast<float*>(
      rtcSetNewGeometryBuffer(geo, RTC_BUFFER_TYPE_NORMAL, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.size()));
  for (size_t i = 0; i < m.size(); ++i) {
    vb[4 * i] = m.pos[i].x, vb[4 * i + 1] = m.pos[i].y, vb[4 * i + 2] = m.pos[i].z, vb[4 * i + 3] = radius;
    nb[3 * i] = m.nrm[i].x, nb[3 * i + 1] = m.nrm[i].y, nb[3 * i + 2] = m.nrm[i].z;
  }
  rtcSetGeometryIntersectFilterFunction(geo, splat_filter);
  rtcCommitGeometry(geo);
  rtcAttachGeometry(rs, geo);
  rtcReleaseGeometry(geo);
  rtcCommitScene(rs);
  const double t_build = since(t0);

  // Photons in passes of about --pass-photons, as the pipeline traces them (rounds.cpp trace_pass).
  const uint64_t passes = ceil_div(photons, std::max<uint64_t>(per_pass, 1));
  const float far = 4.f * s.radius;  // past any segment that leaves the scene
  tbb::enumerable_thread_specific<Accum> accums([&] { return Accum(m.size()); });
  Segments segs;
  uint64_t segments = 0;
  double t_trace = 0, t_query = 0;
  for (uint64_t pass = 0; pass < passes; ++pass) {
    const PhotonRange range = pass_photons(photons, pass, passes);
    TraceConfig tc;
    tc.seed = o.seed;
    tc.first_photon = range.first;
    tc.count = range.count;
    tc.total_photons = power_unit(photons);
    tc.max_bounces = o.max_bounces;
    tc.sobol = o.sampler == Sampler::Sobol;
    segs.clear();
    t0 = Clock::now();
    tracer.trace(tc, segs);
    t_trace += since(t0);
    segments += segs.size();
    t0 = Clock::now();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, segs.size()), [&](const tbb::blocked_range<size_t>& br) {
      SplatContext c;
      rtcInitIntersectContext(&c.ctx);
      c.discs = &discs;
      c.acc = &accums.local();
      for (size_t i = br.begin(); i != br.end(); ++i) {
        const Segment& g = segs[i];
        c.seg = &g;
        const float tfar = (g.t1 >= kNoHit ? far : g.t1) + 64.f * eps_max;
        RTCRayHit rh = make_rayhit(float3{g.o[0], g.o[1], g.o[2]}, float3{g.d[0], g.d[1], g.d[2]}, 0.f, tfar);
        rtcIntersect1(rs, &c.ctx, &rh);
      }
    });
    t_query += since(t0);
  }
  rtcReleaseScene(rs);
  rtcReleaseDevice(dev);

  // The threads' sums, reduced (part of the query time): each vertex's irradiance would be its sum
  // times the power unit over pi r^2. Only the counts are compared with tpde's.
  t0 = Clock::now();
  Accum sum(m.size());
  for (const Accum& a : accums) {
    sum.embree_hits += a.embree_hits;
    for (size_t v = 0; v < m.size(); ++v) {
      sum.hits_front[v] += a.hits_front[v], sum.hits_back[v] += a.hits_back[v];
      for (int k = 0; k < 3; ++k) sum.front[v][k] += a.front[v][k], sum.back[v][k] += a.back[v][k];
    }
  }
  t_query += since(t0);
  uint64_t hits_front = 0, hits_back = 0, hits_sides = 0;
  for (size_t v = 0; v < m.size(); ++v) {
    hits_front += sum.hits_front[v], hits_back += sum.hits_back[v];
    hits_sides += sum.hits_front[v] + (two_sided[v] ? sum.hits_back[v] : 0);
  }
  const uint64_t embree_hits = sum.embree_hits;
  const uint64_t hits = hits_front + hits_back;
  const double total = t_build + t_query;
  std::printf("%s: %zu discs of r = %g, %llu photons in %llu passes, %llu segments (traced in %.2f s, not counted)\n",
              scene_path.c_str(), m.size(), radius, (unsigned long long)photons, (unsigned long long)passes,
              (unsigned long long)segments, t_trace);
  std::printf(
      "| segments | discs | BVH build s | query s | total s | hits (front + back) | on tpde's sides | "
      "Embree disc hits | hits/s |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  std::printf("| %llu | %zu | %.3f | %.2f | %.2f | %llu (%llu + %llu) | %llu | %llu | %.3g |\n",
              (unsigned long long)segments, m.size(), t_build, t_query, total, (unsigned long long)hits,
              (unsigned long long)hits_front, (unsigned long long)hits_back, (unsigned long long)hits_sides,
              (unsigned long long)embree_hits, double(hits) / total);
  if (!json_path.empty()) {
    std::ofstream j(json_path);
    j << "{\"segments\": " << segments << ", \"discs\": " << m.size() << ", \"build_seconds\": " << t_build
      << ", \"query_seconds\": " << t_query << ", \"total_seconds\": " << total << ", \"hits\": " << hits
      << ", \"hits_front\": " << hits_front << ", \"hits_back\": " << hits_back << ", \"hits_sides\": " << hits_sides
      << ", \"embree_hits\": " << embree_hits << ", \"trace_seconds\": " << t_trace << "}\n";
  }
  return 0;
}
