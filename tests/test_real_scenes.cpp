// The shared real scenes solved at the CLI's defaults and checked against what cannot be wrong:
// CornellBox-Original against the reference path tracer (tests/test_reference.cpp) per surface,
// interpolated from the result mesh at random points as a render reads it, the mean difference
// within 5 of its standard errors; Sponza and Sibenik under README's sky and sun read no vertex
// side above 40 W/m^2 (the sky and the sun give a surface facing both 23.1 in red; the stone's
// interreflections do not double it), where the leaks of the past read up to 3,134, and their
// default pictures are exposed for what the camera sees.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include <tpde/output.h>

#include "common/vec.h"
#include "reference/path_tracer.h"
#include "reference/surface_points.h"
#include "test_util.h"

using namespace tpde;

namespace {

Solution solve_defaults(const Scene& s, uint64_t photons, bool day = false) {
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.photons = photons;
  o.refine = Refine::Auto;  // the CLI's default
  if (day) {                // README's --sky 1,1,1 --sun 0.3,1,0.2:20,19,17
    o.sky = {1, 1, 1};
    Sun sun;
    sun.direction = {0.3f, 1.f, 0.2f};
    sun.irradiance = {20, 19, 17};
    o.sun = sun;
  }
  return solve(s, o);
}

// Of an 8-bit render: the fraction of its pixels that are neither near black (every channel under
// 16 of 255) nor blown out (every channel 255), and the mean level over all channels.
std::pair<double, double> exposed_and_mean(const Image& im) {
  size_t fine = 0;
  double sum = 0;
  for (size_t i = 0; i + 2 < im.rgb.size(); i += 3) {
    const uint8_t r = im.rgb[i], g = im.rgb[i + 1], b = im.rgb[i + 2];
    fine += !(r < 16 && g < 16 && b < 16) && !(r == 255 && g == 255 && b == 255);
    sum += double(r) + g + b;
  }
  const double px = double(im.rgb.size() / 3);
  return {double(fine) / px, sum / (3 * px)};
}

}  // namespace

TEST(RealScenes, CornellBoxOriginalMatchesTheReferenceOnEverySurface) {
  const std::string obj = test::shared_dir() + "/scenes/cornell-box-original/CornellBox-Original.obj";
  TPDE_SKIP_WITHOUT_SHARED(obj);
  const LoadResult lr = load_obj(obj);
  const Scene& s = lr.scene;
  const Solution sol = solve_defaults(s, 1000000);
  const std::vector<SurfaceSample> pts = random_surface_points(s, 4000, 7);
  std::vector<ReferencePoint> refs;
  for (const SurfaceSample& p : pts) refs.push_back({p.pos, p.normal});
  const ReferenceTracer rt(s, DistantLights{});
  const std::vector<ReferenceValue> ref = rt.irradiance(refs, 256, 5);
  const MeshLocator loc(sol.mesh, s.offset);
  struct Sums {
    double n = 0, diff = 0, diff2 = 0, ref = 0;
  };
  std::map<std::string, Sums> by_surface;
  for (size_t i = 0; i < pts.size(); ++i) {
    const std::string& name = s.meshes[s.triangles[pts[i].tri].mesh].name;
    if (name == "light") continue;
    const MeshLocator::Location l = loc.locate(pts[i].pos, s.offset, pts[i].normal);
    ASSERT_TRUE(l.found);
    const double e = interpolate_irradiance(sol, l, pts[i].normal);
    Sums& b = by_surface[name];
    const double d = e - ref[i].e[0];
    b.n += 1, b.diff += d, b.diff2 += d * d, b.ref += ref[i].e[0];
  }
  ASSERT_GE(by_surface.size(), 7u);
  for (const auto& [name, b] : by_surface) {
    // The mean of (result - reference) over the surface's points, and its standard error from
    // their spread (the reference's own noise and the result's error together).
    const double mean = b.diff / b.n, sd = std::sqrt(std::max(0.0, b.diff2 / b.n - mean * mean));
    const double se = sd / std::sqrt(b.n);
    std::printf("%-10s %4.0f points: mean reference %.3f, result - reference %+.4f (%+.2f%%) +- %.4f\n", name.c_str(),
                b.n, b.ref / b.n, mean, 100 * mean / (b.ref / b.n), se);
    EXPECT_LE(std::fabs(mean), 5 * se) << name;
  }
}

TEST(RealScenes, SponzaAndSibenikReadNothingAboveWhatTheSkyAndSunCanGive) {
  for (const char* rel : {"sponza/sponza.obj", "sibenik/sibenik.obj"}) {
    const std::string obj = test::shared_dir() + "/scenes/" + rel;
    TPDE_SKIP_WITHOUT_SHARED(obj);
    const LoadResult lr = load_obj(obj);
    const Solution sol = solve_defaults(lr.scene, 200000, true);
    double peak = 0;
    for (size_t v = 0; v < sol.mesh.size(); ++v)
      for (int c = 0; c < 3; ++c)
        peak = std::max({peak, sol.irradiance[v][size_t(c)], sol.irradiance_back[v][size_t(c)]});
    std::printf("%s: the brightest vertex side reads %.1f W/m^2\n", rel, peak);
    EXPECT_LE(peak, 40.0) << rel;
    // The default picture, as `--image` draws it: the exposure follows what the camera sees, not
    // the sunlit outside walls, which by area set an exposure that leaves Sibenik's nave black
    // (14% of the picture exposed, mean level 4). At 200 k photons, over half of Sibenik's vertex
    // sides have yet to see an indirect photon, so its shadows are black whatever the exposure
    // (at 1 M: 63%, mean 83).
    RenderOptions ro;
    ro.width = 160, ro.height = 120, ro.sky = {1.f, 1.f, 1.f};
    const auto [exposed, mean] = exposed_and_mean(render_image(lr.scene, sol, ro));
    ro.exposure = auto_exposure(lr.scene, sol);
    const auto [by_area, by_area_mean] = exposed_and_mean(render_image(lr.scene, sol, ro));
    std::printf("%s: %.0f%% of the default picture exposed, mean level %.0f (by the scene's area: %.0f%%, %.0f)\n", rel,
                100 * exposed, mean, 100 * by_area, by_area_mean);
    EXPECT_GE(exposed, 0.3) << rel;
    EXPECT_GE(mean, 30.0) << rel;
    EXPECT_LE(mean, 200.0) << rel;
  }
}
