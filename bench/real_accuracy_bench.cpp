// tpde-bench-real: a result of tpde-cl on a real scene against the reference path tracer
// (reference/path_tracer.h), where users look. Random points on the scene's surfaces (both sides
// of each) are located on the result mesh and the result is interpolated there as a render
// interpolates it; the reference is traced at the points and at the corners of the result
// triangles that hold them (a thousandth of the way into those triangles: side_point). Printed,
// as one JSON object:
// - seen: sum |interpolated result - reference at the point| / sum reference (luminance), and
//   its split into the estimate at the vertices (the result against the reference at the same
//   corners, interpolated alike) and the mesh (the reference at the corners, interpolated,
//   against the reference at the point); bias: the signed sum;
// - the same on the floor (the upward sides at the height most of them share) and on the floor's contact
//   band (within 2% of the bounding radius of a face turned more than 30 degrees from it);
// - a path tracer given the run's wall time over all of the result's vertex sides, interpolated
//   the same way (its paths per vertex side from the reference's measured rate);
// - the reference's own noise (0.8 sigma summed, relative), the peak of the result against the
//   brightest reference value (of the points and of the result's 16 brightest vertex sides), the
//   vertex sides above 1.2 times it, and the worst of those 16 sides against the reference at
//   themselves, each less two of its error bars and the reference plus two of its own (with
//   TPDE_BENCH_TOP set, those 16 are listed on stderr);
// - the error bars' coverage: of the lit corners (reference above 1% of the mean; the backs of
//   one-sided vertices, which the result does not estimate, counted apart), the fractions
//   whose result lies within 1 and 2 of its error bars of the reference: the result's combined
//   error sqrt(stderr^2 + bias^2), as the summary and --target-error use it, and the reference's
//   noise, added in quadrature (with TPDE_BENCH_MISS set, the corners beyond two are listed on
//   stderr).
// The scene and its lights are given as tpde-cl's arguments after `--`; the point references are
// cached in --cache by scene, lights, count, paths and seed.
#include <embree3/rtcore.h>
#include <tbb/global_control.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <tpde/tpde.h>

#include "apps/cli_options.h"
#include "common/vec.h"
#include "reference/path_tracer.h"
#include "reference/surface_points.h"

using namespace tpde;

namespace {

double lum3(const std::array<double, 3>& c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

uint64_t fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

// Reference values at points, read from or written to a cache file named by the key's hash.
std::vector<ReferenceValue> cached(const std::string& dir, const std::string& key, size_t n,
                                   const std::function<std::vector<ReferenceValue>()>& compute) {
  if (dir.empty()) return compute();
  std::filesystem::create_directories(dir);
  char name[64];
  std::snprintf(name, sizeof name, "ref-%016llx.bin", (unsigned long long)fnv1a(key));
  const std::filesystem::path path = std::filesystem::path(dir) / name;
  {
    std::ifstream f(path, std::ios::binary);
    std::string stored(key.size(), '\0');
    std::vector<ReferenceValue> v(n);
    if (f && f.read(stored.data(), std::streamsize(key.size())) && stored == key &&
        f.read(reinterpret_cast<char*>(v.data()), std::streamsize(n * sizeof(ReferenceValue))))
      return v;
  }
  std::vector<ReferenceValue> v = compute();
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    f.write(key.data(), std::streamsize(key.size()));
    f.write(reinterpret_cast<const char*>(v.data()), std::streamsize(n * sizeof(ReferenceValue)));
  }
  std::filesystem::rename(tmp, path);
  return v;
}

// Sums of a category: |result - ref|, result - ref, |ref at corners - ref|, |result - ref at
// corners| (the estimate at vertices), the equal-time path tracer's |pt - ref|, ref, 0.8 sigma.
struct Sums {
  double seen = 0, bias = 0, mesh = 0, vertices = 0, pt = 0, ref = 0, noise = 0;
  uint64_t points = 0;
  void add(double est, double ref_p, double ref_corners, double pt_p, double sigma) {
    seen += std::fabs(est - ref_p);
    bias += est - ref_p;
    mesh += std::fabs(ref_corners - ref_p);
    vertices += std::fabs(est - ref_corners);
    pt += std::fabs(pt_p - ref_p);
    ref += ref_p;
    noise += 0.8 * sigma;
    ++points;
  }
  std::string json() const {
    char b[512];
    const double r = ref > 0 ? ref : 1;
    std::snprintf(b, sizeof b,
                  "{\"points\": %llu, \"seen\": %.5f, \"vertices\": %.5f, \"mesh\": %.5f, \"bias\": %.5f, "
                  "\"path_tracer\": %.5f, \"reference_noise\": %.5f, \"mean_reference\": %.6g}",
                  (unsigned long long)points, seen / r, vertices / r, mesh / r, bias / r, pt / r, noise / r,
                  points ? ref / double(points) : 0.0);
    return b;
  }
};

}  // namespace

int main(int argc, char** argv) {
  // Split at "--": this tool's flags before, tpde-cl's scene and light flags after.
  int split = argc;
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--") split = i;
  CLI::App app{"tpde-bench-real: a tpde-cl result against the reference path tracer (see the source's header)"};
  std::string result, cache, label;
  size_t count = 1000;
  uint64_t paths = 1024, seed = 1;
  double wall = 0;
  int threads = 0;
  app.add_option("--result", result, "The tpde-cl result (PLY or glTF)")->required();
  app.add_option("--points", count, "Random surface points (each with both sides)")->capture_default_str();
  app.add_option("--paths", paths, "Reference paths per point and per corner")->capture_default_str();
  app.add_option("--seed", seed, "Seed of the points and the reference")->capture_default_str();
  app.add_option("--wall", wall, "The run's wall time in seconds (for the equal-time path tracer; 0: none)");
  app.add_option("--cache", cache, "Folder for the point references");
  app.add_option("--label", label, "A name for the run, copied to the output");
  app.add_option("--threads", threads, "Worker threads (default: all)");
  std::string dump;
  app.add_option("--dump", dump,
                 "Write every point side as CSV: x,y,z,nx,ny,nz,mesh,result,reference,corners,pt,floor,contact");
  try {
    app.parse(split, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (split + 1 >= argc) {
    std::cerr << "tpde-bench-real: give the scene and its light flags after --\n";
    return 2;
  }
  std::vector<char*> cli_argv{argv[0]};
  for (int i = split + 1; i < argc; ++i) cli_argv.push_back(argv[i]);
  cli::Command cmd;
  if (const int st = cli::parse(int(cli_argv.size()), cli_argv.data(), cmd); st >= 0) return st;
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  try {
    LoadResult lr = load_scene(cmd.scene);
    Scene& scene = lr.scene;
    for (const auto& [name, ke] : cmd.emit) scene.set_emission(name, ke);
    const DistantLights lights = distant_lights(cmd.solve);
    const ReferenceTracer rt(scene, lights, cmd.solve.two_sided_emitters);
    const float3 up = lights.up;

    // The points, both sides of each.
    const std::vector<SurfaceSample> samples = random_surface_points(scene, count, seed);
    std::vector<ReferencePoint> pts;
    for (const SurfaceSample& s : samples) {
      pts.push_back({s.pos, s.normal});
      pts.push_back({s.pos, s.normal * -1.f});
    }
    std::string key = "v1|" + std::filesystem::absolute(cmd.scene).string() + "|" +
                      std::to_string(std::filesystem::file_size(cmd.scene)) + "|";
    for (int i = split + 2; i < argc; ++i) key += std::string(argv[i]) + " ";
    key += "|" + std::to_string(count) + "|" + std::to_string(paths) + "|" + std::to_string(seed);
    const auto t_points = std::chrono::steady_clock::now();
    const std::vector<ReferenceValue> ref_pts =
        cached(cache, key, pts.size(), [&] { return rt.irradiance(pts, paths, seed); });
    const double points_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_points).count();

    // The floor: the lit upward sides at the height that holds most of them (bins of 1% of the
    // bounding diameter; the bin and its neighbours), so that neither table tops nor the hidden
    // inside of a floor slab count.
    const float bin = 0.02f * scene.radius;
    double mean_ref = 0;
    for (const ReferenceValue& r : ref_pts) mean_ref += lum3(r.e) / double(ref_pts.size());
    std::map<long, size_t> by_height;
    for (size_t i = 0; i < pts.size(); ++i)
      if (dot(pts[i].normal, up) > 0.95f && lum3(ref_pts[i].e) > 0.01 * mean_ref)
        ++by_height[std::lround(dot(pts[i].pos, up) / bin)];
    long floor_bin = 0;
    size_t most = 0;
    for (const auto& [b, k] : by_height)
      if (k > most) most = k, floor_bin = b;
    auto on_floor = [&](const ReferencePoint& p) {
      return dot(p.normal, up) > 0.95f && std::labs(std::lround(dot(p.pos, up) / bin) - floor_bin) <= 1;
    };
    // The contact band: within 2% of the bounding radius of a face turned > 30 degrees from theirs.
    const EmbreeScene near_scene(scene);
    const std::vector<float3> scene_fn = scene.face_normals();
    auto near_contact = [&](const SurfaceSample& s) {
      struct Q {
        const Scene* sc;
        const std::vector<float3>* fn;
        float3 n;
        bool hit = false;
      } q{&scene, &scene_fn, s.normal};
      RTCPointQuery pq;
      pq.x = s.pos.x, pq.y = s.pos.y, pq.z = s.pos.z, pq.time = 0.f, pq.radius = 0.02f * scene.radius;
      RTCPointQueryContext ctx;
      rtcInitPointQueryContext(&ctx);
      rtcPointQuery(
          near_scene.get(), &pq, &ctx,
          [](RTCPointQueryFunctionArguments* a) {
            auto* q = static_cast<Q*>(a->userPtr);
            if (q->hit || std::fabs(dot((*q->fn)[a->primID], q->n)) > 0.866f) return false;
            const Triangle& t = q->sc->triangles[a->primID];
            const float3 p{a->query->x, a->query->y, a->query->z};
            // Within the radius of the triangle's plane and of its bounding box (a cheap, slightly
            // generous distance).
            float3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
            for (uint32_t v : t.v) {
              const float3 x = q->sc->positions[v];
              lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
              hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
            }
            const float3 c{std::clamp(p.x, lo.x, hi.x), std::clamp(p.y, lo.y, hi.y), std::clamp(p.z, lo.z, hi.z)};
            const float plane = std::fabs(dot(p - q->sc->positions[t.v[0]], (*q->fn)[a->primID]));
            if (length(c - p) <= a->query->radius && plane <= a->query->radius) q->hit = true;
            return false;
          },
          &q);
      return q.hit;
    };

    // The result and the corners that hold the points.
    const SavedResult saved = read_result(result);
    const SampleMesh& m = saved.solution.mesh;
    const Solution& sol = saved.solution;
    const MeshLocator locator(m, saved.scene.offset);
    // A result vertex side as a reference point (in the reference scene's frame), and its combined
    // error bar sqrt(stderr^2 + bias^2) per channel.
    // Read a thousandth of the way from the vertex into one of its triangles `tri`: the value a
    // render shows there is the limit from inside its triangles, and at the vertex itself the
    // reference can sit on another surface's edge (a contact split puts vertices exactly there),
    // where its rays start inside that surface: Sibenik's sunlit vertices read 2.4 against 22.7 a
    // hundred-thousandth of the way in.
    auto side_point = [&](uint32_t v, bool back, uint32_t tri) {
      const auto& t = m.tris[tri];
      const float3 inside = (m.pos[t[0]] + m.pos[t[1]] + m.pos[t[2]]) * (1.f / 3.f);
      const float3 p = m.pos[v] + (inside - m.pos[v]) * 1e-3f;
      return ReferencePoint{float3{float(double(p.x) + saved.scene.offset[0] - scene.offset[0]),
                                   float(double(p.y) + saved.scene.offset[1] - scene.offset[1]),
                                   float(double(p.z) + saved.scene.offset[2] - scene.offset[2])},
                            back ? m.nrm[v] * -1.f : m.nrm[v]};
    };
    auto side_bar = [&](uint32_t v, bool back) {
      const auto& se = back ? sol.irradiance_stderr_back : sol.irradiance_stderr;
      const auto& bias = back ? sol.irradiance_bias_back : sol.irradiance_bias;
      std::array<double, 3> bar{0, 0, 0};
      for (size_t c = 0; c < 3; ++c) bar[c] = std::hypot(se.empty() ? 0.0 : se[v][c], bias.empty() ? 0.0 : bias[v][c]);
      return bar;
    };
    struct Placed {
      MeshLocator::Location loc;
      std::array<int64_t, 3> corner{-1, -1, -1};  // index into the corner list, per triangle corner
    };
    std::vector<Placed> placed(pts.size());
    std::map<std::pair<uint32_t, int>, int64_t> corner_index;  // (vertex, side) -> index
    std::vector<ReferencePoint> corners;
    std::vector<std::array<double, 3>> corner_est, corner_se;
    std::vector<uint8_t> corner_estimated;  // not the back of a one-sided vertex (not estimated)
    uint64_t unplaced = 0;
    double worst_distance = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      const SurfaceSample& s = samples[i / 2];
      if (i % 2 == 0)
        placed[i].loc = locator.locate(s.pos, scene.offset, s.normal);
      else
        placed[i].loc = placed[i - 1].loc;
      if (!placed[i].loc.found || placed[i].loc.distance > 1e-3f * scene.radius) {
        placed[i].loc.found = false;
        unplaced += i % 2 == 0;
        continue;
      }
      worst_distance = std::max(worst_distance, double(placed[i].loc.distance));
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = m.tris[placed[i].loc.tri][size_t(k)];
        const bool front = dot(m.nrm[v], pts[i].normal) >= 0.f;
        const auto [it, fresh] = corner_index.try_emplace({v, front ? 0 : 1}, int64_t(corners.size()));
        if (fresh) {
          corners.push_back(side_point(v, !front, placed[i].loc.tri));
          corner_est.push_back(front ? sol.irradiance[v] : sol.irradiance_back[v]);
          corner_se.push_back(side_bar(v, !front));
          corner_estimated.push_back(front || (!sol.two_sided.empty() && sol.two_sided[v]));
        }
        placed[i].corner[size_t(k)] = it->second;
      }
    }
    const auto t_corners = std::chrono::steady_clock::now();
    const std::vector<ReferenceValue> ref_corners = rt.irradiance(corners, paths, seed + 1);
    const double corner_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_corners).count();
    // The equal-time path tracer: the run's wall time spread over every vertex side of the result.
    uint64_t result_sides = 0;
    for (size_t v = 0; v < m.size(); ++v) result_sides += 1 + (sol.two_sided.empty() ? 0 : sol.two_sided[v]);
    const double rate = double(corners.size()) * double(paths) / std::max(corner_seconds, 1e-9);  // paths/s
    const uint64_t pt_paths = wall > 0 ? std::max<uint64_t>(1, uint64_t(wall * rate / double(result_sides))) : 0;
    std::vector<ReferenceValue> pt;
    if (pt_paths) pt = rt.irradiance(corners, pt_paths, seed + 2);

    Sums all, floor, contact;
    double ref_peak = 0;
    for (size_t i = 0; i < pts.size(); ++i) ref_peak = std::max(ref_peak, lum3(ref_pts[i].e));
    std::ofstream dump_file;
    if (!dump.empty()) dump_file.open(dump);
    for (size_t i = 0; i < pts.size(); ++i) {
      if (!placed[i].loc.found) continue;
      double est = 0, rc = 0, ptv = 0;
      for (int k = 0; k < 3; ++k) {
        const double w = placed[i].loc.weight[size_t(k)];
        const size_t c = size_t(placed[i].corner[size_t(k)]);
        est += w * lum3(corner_est[c]);
        rc += w * lum3(ref_corners[c].e);
        ptv += pt.empty() ? 0.0 : w * lum3(pt[c].e);
      }
      const double rp = lum3(ref_pts[i].e), sigma = lum3(ref_pts[i].se);
      if (dump_file) {
        const float3 w = pts[i].pos;
        const uint32_t mesh_id = scene.triangles[samples[i / 2].tri].mesh;
        const bool fl = on_floor(pts[i]);
        dump_file << w.x + scene.offset[0] << "," << w.y + scene.offset[1] << "," << w.z + scene.offset[2] << ","
                  << pts[i].normal.x << "," << pts[i].normal.y << "," << pts[i].normal.z << ","
                  << scene.meshes[mesh_id].name << "," << est << "," << rp << "," << rc << "," << ptv << "," << fl
                  << "," << (fl && near_contact(samples[i / 2])) << "\n";
      }
      all.add(est, rp, rc, ptv, sigma);
      const bool is_floor = on_floor(pts[i]);
      if (is_floor) {
        floor.add(est, rp, rc, ptv, sigma);
        if (near_contact(samples[i / 2])) contact.add(est, rp, rc, ptv, sigma);
      }
    }
    // The bars' coverage at the lit corners.
    uint64_t lit = 0, within1 = 0, within2 = 0, unestimated = 0;
    for (size_t c = 0; c < corners.size(); ++c) {
      const double ref = lum3(ref_corners[c].e);
      if (!(ref > 0.01 * mean_ref)) continue;
      if (!corner_estimated[c]) {
        ++unestimated;
        continue;
      }
      const double s = std::hypot(lum3(corner_se[c]), lum3(ref_corners[c].se));
      const double z = s > 0 ? std::fabs(lum3(corner_est[c]) - ref) / s : INFINITY;
      ++lit, within1 += z <= 1, within2 += z <= 2;
      if (std::getenv("TPDE_BENCH_MISS") && z > 2)
        std::fprintf(stderr, "miss %zu: est %.4g ref %.4g bar %.3g refse %.3g z %.1f at %g %g %g n %g %g %g\n", c,
                     lum3(corner_est[c]), ref, lum3(corner_se[c]), lum3(ref_corners[c].se), z,
                     corners[c].pos.x + scene.offset[0], corners[c].pos.y + scene.offset[1],
                     corners[c].pos.z + scene.offset[2], corners[c].normal.x, corners[c].normal.y, corners[c].normal.z);
    }
    // The reference's brightest: of the random points and of the result's own brightest sides (a
    // small bright spot the points miss is no excess where the result finds it).
    std::vector<std::pair<double, std::pair<uint32_t, int>>> bright;
    for (size_t v = 0; v < m.size(); ++v) {
      bright.push_back({lum3(sol.irradiance[v]), {uint32_t(v), 0}});
      if (!sol.two_sided.empty() && sol.two_sided[v])
        bright.push_back({lum3(sol.irradiance_back[v]), {uint32_t(v), 1}});
    }
    const size_t top = std::min<size_t>(16, bright.size());
    std::partial_sort(bright.begin(), bright.begin() + long(top), bright.end(),
                      [](const auto& a, const auto& b) { return a.first > b.first; });
    // Each vertex's largest triangle, into which its reference point is moved (side_point).
    std::vector<uint32_t> fan_tri(m.size(), 0);
    std::vector<float> fan_area(m.size(), -1.f);
    for (uint32_t t = 0; t < m.tris.size(); ++t) {
      const auto& f = m.tris[t];
      const float a = length(cross(m.pos[f[1]] - m.pos[f[0]], m.pos[f[2]] - m.pos[f[0]]));
      for (const uint32_t v : f)
        if (a > fan_area[v]) fan_area[v] = a, fan_tri[v] = t;
    }
    std::vector<ReferencePoint> top_points;
    for (size_t k = 0; k < top; ++k) {
      const auto [v, side] = bright[k].second;
      top_points.push_back(side_point(v, side != 0, fan_tri[v]));
    }
    const std::vector<ReferenceValue> ref_top = rt.irradiance(top_points, paths, seed + 3);
    double top_ratio = 0;  // the worst of the brightest sides against the reference at themselves
    for (size_t k = 0; k < top; ++k) {
      ref_peak = std::max(ref_peak, lum3(ref_top[k].e));
      // Beyond both error bars (the result's combined, two each): brighter than the lights make it,
      // not noise. A buried vertex (the reference 0) reads lit for interpolation's sake: no excess.
      const auto [v, side] = bright[k].second;
      const std::array<double, 3> bar = side_bar(v, side != 0);
      const double r = lum3(ref_top[k].e) + 2 * lum3(ref_top[k].se);
      if (r > 0) top_ratio = std::max(top_ratio, (bright[k].first - 2 * lum3(bar)) / r);
      if (std::getenv("TPDE_BENCH_TOP"))
        std::fprintf(stderr, "top %zu: vertex %u side %d: %.4g against %.4g (se %.2g) at %g %g %g\n", k,
                     bright[k].second.first, bright[k].second.second, bright[k].first, lum3(ref_top[k].e),
                     lum3(ref_top[k].se), top_points[k].pos.x + scene.offset[0], top_points[k].pos.y + scene.offset[1],
                     top_points[k].pos.z + scene.offset[2]);
    }
    const double peak = top ? bright[0].first : 0.0;
    uint64_t above = 0;
    for (const auto& b : bright) above += b.first > 1.2 * ref_peak;
    std::printf(
        "{\"label\": \"%s\", \"scene\": \"%s\", \"result\": \"%s\", \"wall_seconds\": %.3f, \"vertices\": %zu, "
        "\"result_sides\": %llu, \"points\": %zu, \"unplaced\": %llu, \"paths\": %llu, \"corners\": %zu,\n"
        " \"all\": %s,\n \"floor\": %s,\n \"contact\": %s,\n"
        " \"path_tracer_paths\": %llu, \"reference_paths_per_second\": %.4g, \"reference_seconds\": %.2f, "
        "\"peak_ratio\": %.4f, \"sides_above_peak\": %llu, \"top_ratio\": %.4f, \"worst_placement\": %.3g,\n"
        " \"coverage\": {\"corners\": %llu, \"within1\": %.4f, \"within2\": %.4f, \"unestimated\": %llu}}\n",
        label.c_str(), cmd.scene.c_str(), result.c_str(), wall, m.size(), (unsigned long long)result_sides, count,
        (unsigned long long)unplaced, (unsigned long long)paths, corners.size(), all.json().c_str(),
        floor.json().c_str(), contact.json().c_str(), (unsigned long long)pt_paths, rate,
        points_seconds + corner_seconds, ref_peak > 0 ? peak / ref_peak : 0.0, (unsigned long long)above, top_ratio,
        worst_distance / scene.radius, (unsigned long long)lit, lit ? double(within1) / double(lit) : 0.0,
        lit ? double(within2) / double(lit) : 0.0, (unsigned long long)unestimated);
  } catch (const std::exception& e) {
    std::cerr << "tpde-bench-real: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
