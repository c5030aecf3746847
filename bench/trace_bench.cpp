// tpde-bench-trace: where tracing time goes (issue #5). Traces a scene's photons with the Tracer,
// then casts the same segments' rays again, (1) through Tracer::nearest_two (the two-hit filter
// query that tracing runs) and (2) through a plain Embree scene of the same triangles with the
// same flags but no filter (Embree's own nearest-hit traversal), all on every core. The gaps
// between the three rates are the filter's cost and the per-photon work around the queries.
#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>

#include <tpde/load.h>
#include "trace/embree_ray.h"
#include "trace/tracer.h"

using namespace tpde;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  CLI::App app{"Tracing against Embree's own traversal on the same rays", "tpde-bench-trace"};
  std::string scene_path;
  uint64_t photons = 1500000;
  app.add_option("scene", scene_path)->required();
  app.add_option("--photons", photons)->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  LoadResult lr = load_obj(scene_path);
  const Scene& s = lr.scene;
  Tracer tracer(s);
  TraceConfig tc;
  tc.count = tc.total_photons = photons;
  Segments segs;
  tracer.trace(tc, segs);  // warm-up: faults in the segment array
  segs.clear();
  auto t0 = Clock::now();
  tracer.trace(tc, segs);
  const double t_trace = std::chrono::duration<double>(Clock::now() - t0).count();
  const size_t n = segs.size();

  std::atomic<uint64_t> sink{0};
  t0 = Clock::now();
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    const Segment& g = segs[i];
    Hit h[2];
    tracer.nearest_two(float3{g.o[0], g.o[1], g.o[2]}, float3{g.d[0], g.d[1], g.d[2]}, g.origin_tri, h);
    if (h[0].mesh == 0xFFFFFFFEu) sink++;
  });
  const double t_two = std::chrono::duration<double>(Clock::now() - t0).count();

  RTCDevice dev = rtcNewDevice(nullptr);
  RTCScene rs = rtcNewScene(dev);
  rtcSetSceneFlags(rs, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(rs, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geo = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geo, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), s.positions.size()));
  for (size_t i = 0; i < s.positions.size(); ++i)
    v[3 * i] = s.positions[i].x, v[3 * i + 1] = s.positions[i].y, v[3 * i + 2] = s.positions[i].z;
  auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geo, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(uint32_t), s.triangles.size()));
  for (size_t i = 0; i < s.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) idx[3 * i + k] = s.triangles[i].v[k];
  rtcCommitGeometry(geo);
  rtcAttachGeometry(rs, geo);
  rtcReleaseGeometry(geo);
  rtcCommitScene(rs);
  const float tnear = 1e-6f * s.radius;
  t0 = Clock::now();
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    const Segment& g = segs[i];
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh = make_rayhit(float3{g.o[0], g.o[1], g.o[2]}, float3{g.d[0], g.d[1], g.d[2]}, tnear, INFINITY);
    rtcIntersect1(rs, &ctx, &rh);
    if (rh.hit.geomID == 0xFFFFFFFEu) sink++;
  });
  const double t_raw = std::chrono::duration<double>(Clock::now() - t0).count();
  rtcReleaseScene(rs);
  rtcReleaseDevice(dev);

  std::printf("%s: %zu triangles, %llu photons, %zu segments\n", scene_path.c_str(), s.triangles.size(),
              (unsigned long long)photons, n);
  std::printf("| stage | seconds | M segments/s |\n|---|---|---|\n");
  std::printf("| tracing (Tracer::trace) | %.3f | %.2f |\n", t_trace, n / t_trace * 1e-6);
  std::printf("| two-hit queries alone (nearest_two) | %.3f | %.2f |\n", t_two, n / t_two * 1e-6);
  std::printf("| Embree nearest hit, no filter | %.3f | %.2f |\n", t_raw, n / t_raw * 1e-6);
  return sink.load() == 12345 ? 1 : 0;
}
