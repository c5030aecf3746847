// The first picture (issue 17): the automatic exposure weighs vertices by surface area, --exposure
// sets the mesh's colours as well as the image's, a scene that encloses its centre is seen from
// inside, and the camera and exposures used are printed and recorded in --stats.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>

#include <tpde/tpde.h>

#include "common/vec.h"
#include "output/mesh_values.h"
#include "output/ply_reader.h"
#include "output/tonemap.h"
#include "test_util.h"
#include "testkit/scene_gen.h"
#include "trace/embree_ray.h"
#include "trace/embree_scene.h"

using namespace tpde;

// 1,000 bright vertices on a tiny area and a few dim ones on a large one: a percentile over
// vertices would take the bright value, the area-weighted one takes the dim.
TEST(Exposure, WeighsVerticesByArea) {
  std::vector<std::array<double, 3>> v;
  std::vector<double> w;
  for (int i = 0; i < 1000; ++i) v.push_back({100, 100, 100}), w.push_back(0.001);
  for (int i = 0; i < 4; ++i) v.push_back({1, 1, 1}), w.push_back(25);
  EXPECT_DOUBLE_EQ(auto_exposure(v, w), 1.0);
  // Equal weights: the 95th percentile of the values.
  std::vector<std::array<double, 3>> ramp;
  for (int i = 1; i <= 100; ++i) ramp.push_back({double(i), double(i), double(i)});
  EXPECT_DOUBLE_EQ(auto_exposure(ramp, std::vector<double>(100, 1.0)), 1.0 / 95);
}

TEST(Exposure, VertexAreasSumToTheMeshArea) {
  SampleMesh m;
  m.pos = {{0, 0, 0}, {2, 0, 0}, {2, 3, 0}, {0, 3, 0}};
  m.tris = {{0, 1, 2}, {0, 2, 3}};
  const std::vector<double> a = vertex_areas(m);
  EXPECT_NEAR(a[0] + a[1] + a[2] + a[3], 6.0, 1e-6);
  EXPECT_NEAR(a[0], 2.0, 1e-6);  // in both triangles: 3 / 3 + 3 / 3
  EXPECT_NEAR(a[1], 1.0, 1e-6);
}

// CornellBox-Sphere: 1,092 of its 1,116 vertices lie on two near-black spheres. Weighed by vertex
// count, 87.5% of the surface would saturate; by area at most 5% may (plus the vertices at the threshold).
TEST(Exposure, FewSurfacesSaturateOnTheSphereBox) {
  const std::string obj = test::shared_dir() + "/scenes/cornell-box-sphere/CornellBox-Sphere.obj";
  TPDE_SKIP_WITHOUT_SHARED(obj);
  LoadResult lr = load_obj(obj);
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.photons = 100000;
  const Solution sol = solve(lr.scene, o);
  const double x = auto_exposure(lr.scene, sol) / M_PI;
  const std::vector<double> area = vertex_areas(sol.mesh);
  double total = 0, saturated = 0;
  for (size_t v = 0; v < sol.mesh.size(); ++v) {
    if (lr.scene.materials[sol.mesh.material[v]].emits()) continue;
    const auto b = lit_side(sol, v);
    total += area[v];
    if (luminance(std::array<float, 3>{float(b[0]), float(b[1]), float(b[2])}) * x > 1.0 + 1e-6) saturated += area[v];
  }
  EXPECT_LE(saturated / total, 0.05);
}

// --exposure X: the PLY colours are srgb8(B/pi X) of the lit side, without an image too.
TEST(Exposure, SetsThePlyColours) {
  auto dir = test::scratch_dir("exposure-ply");
  write_cornell_box((dir / "cb.obj").string(), 100.0);
  const std::string base = "--device cpu --photons 20000 -q " + (dir / "cb.obj").string();
  ASSERT_EQ(test::run_cli(base + " -o " + (dir / "auto.ply").string()).status, 0);
  const auto r = test::run_cli(base + " --exposure 0.05 -o " + (dir / "x.ply").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const PlyFile a = read_ply((dir / "auto.ply").string()), p = read_ply((dir / "x.ply").string());
  EXPECT_NE(a.vertex.at("red"), p.vertex.at("red"));
  const char* ch[3] = {"r", "g", "b"};
  const char* colour[3] = {"red", "green", "blue"};
  for (size_t v = 0; v < p.vertex.at("x").size(); ++v) {
    double front[3], back[3];
    for (int c = 0; c < 3; ++c) {
      front[c] = p.vertex.at(std::string("radiosity_") + ch[c])[v];
      back[c] = p.vertex.at(std::string("back_radiosity_") + ch[c])[v];
    }
    auto lum = [](const double* c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; };
    const double* lit = lum(back) > lum(front) ? back : front;
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(p.vertex.at(colour[c])[v], srgb8(lit[c] / M_PI * 0.05), 1.0) << v;
  }
}

// The camera and the exposures used are in --stats and on stderr in --camera syntax; the printed
// camera, given back, renders the same picture.
TEST(Camera, IsPrintedAndRecordedAndReadBack) {
  auto dir = test::scratch_dir("camera-print");
  write_furnace_box((dir / "box.obj").string(), FurnaceBox{});
  const std::string base =
      "--device cpu --photons 20000 --size 48x32 " + (dir / "box.obj").string() + " -o " + (dir / "box.ply").string();
  const auto r = test::run_cli(base + " --image " + (dir / "a.png").string() + " --stats " + (dir / "s.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(test::slurp(dir / "s.json"));
  ASSERT_TRUE(j.contains("camera") && j.contains("exposure") && j.contains("image_exposure")) << j.dump();
  const std::string cam = j["camera"];
  EXPECT_NE(r.output.find("--camera \"" + cam + "\""), std::string::npos) << r.output;
  EXPECT_GT(double(j["exposure"]), 0.0);
  EXPECT_NO_THROW(parse_camera(cam));
  ASSERT_EQ(test::run_cli(base + " -q --image " + (dir / "b.png").string() + " --camera \"" + cam + "\"").status, 0);
  EXPECT_EQ(test::slurp(dir / "a.png"), test::slurp(dir / "b.png"));
}

// A closed box encloses its centre: the default eye stands inside it. An open scene (a lamp over
// a floor) is framed from outside its bounding sphere, and a scene's own camera comment wins.
TEST(Camera, DefaultIsInsideAnEnclosure) {
  auto dir = test::scratch_dir("camera-inside");
  write_furnace_box((dir / "box.obj").string(), FurnaceBox{});  // the cube [-1, 1]^3
  const Camera in = default_camera(load_obj((dir / "box.obj").string()).scene);
  for (float c : {in.eye.x, in.eye.y, in.eye.z}) EXPECT_LT(std::fabs(c), 1.f);
  EXPECT_GT(in.fov_degrees, 45.f);
  write_light_over_floor((dir / "lf.obj").string(), LightOverFloor{});
  const Scene lf = load_obj((dir / "lf.obj").string()).scene;
  const Camera out = default_camera(lf);
  const float d = std::sqrt(float(std::pow(out.eye.x - lf.offset[0], 2) + std::pow(out.eye.y - lf.offset[1], 2) +
                                  std::pow(out.eye.z - lf.offset[2], 2)));
  EXPECT_GT(d, lf.radius);
  write_cornell_box((dir / "cb.obj").string());
  const Scene cb = load_obj((dir / "cb.obj").string()).scene;
  if (cb.camera) {
    EXPECT_EQ(format_camera(default_camera(cb)), format_camera(*cb.camera));
  }
}

// The open Cornell box (no camera comment in the McGuire file) is seen through its open side.
TEST(Camera, OpenBoxIsSeenThroughItsOpening) {
  const std::string obj = test::shared_dir() + "/scenes/cornell-box-original/CornellBox-Original.obj";
  TPDE_SKIP_WITHOUT_SHARED(obj);
  const Scene s = load_obj(obj).scene;
  ASSERT_FALSE(s.camera);
  const Camera c = default_camera(s);
  // The box spans x, z in about [-1, 1] around its centre and is open towards +z.
  EXPECT_GT(c.eye.z - float(s.offset[2]), 0.5f * s.radius) << format_camera(c);
  EXPECT_LT(c.target.z, c.eye.z);
}

namespace {

// What the default camera shows of a scene, from its primary rays on a 64 x 48 grid (4:3, the
// default image's shape): the fraction that meets a surface, that meets an emitter, and that meets
// the subject (meshes that neither emit nor span most of the scene).
struct Framing {
  double surface = 0, emitter = 0, subject = 0;
};

Framing frame_of(const Scene& s, const Camera& c) {
  const EmbreeScene rtc(s);
  const float3 off{float(s.offset[0]), float(s.offset[1]), float(s.offset[2])};
  const float3 f = normalize(c.target - c.eye), r = normalize(cross(f, c.up)), u = cross(r, f);
  const float t = std::tan(0.5f * c.fov_degrees * float(M_PI) / 180.f);
  std::vector<float> extent(s.meshes.size(), 0.f);
  for (size_t k = 0; k < s.meshes.size(); ++k) {
    float3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t i = s.meshes[k].first_tri; i < s.meshes[k].first_tri + s.meshes[k].tri_count; ++i)
      for (uint32_t v : s.triangles[i].v) {
        const float3 p = s.positions[v];
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
      }
    extent[k] = length(hi - lo);
  }
  Framing fr;
  const int W = 64, H = 48;
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      const float x = (2.f * (float(i) + 0.5f) / W - 1.f) * t * 4.f / 3.f, y = (1.f - 2.f * (float(j) + 0.5f) / H) * t;
      RTCRayHit rh = make_rayhit(c.eye - off, normalize(f + r * x + u * y), 0.f, INFINITY);
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      rtcIntersect1(rtc.get(), &ctx, &rh);
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
      const Triangle& tri = s.triangles[rh.hit.primID];
      const bool emits = s.materials[tri.material].emits();
      fr.surface += 1, fr.emitter += emits, fr.subject += !emits && extent[tri.mesh] <= s.radius;
    }
  fr.surface /= W * H, fr.emitter /= W * H, fr.subject /= W * H;
  return fr;
}

}  // namespace

// Issue 37: the default camera frames what each shared scene is about. Interiors are seen from
// inside, filling the frame with surfaces; the Cornell boxes from outside their opening with the
// light in view and most of the frame on the box (the eye in the opening plane saw no light); the
// Mori knob (an object on a backdrop under a light panel) from a distance at which the knob, not
// the backdrop, fills a tenth of the frame (framing the whole scene, it filled under 1%).
TEST(Camera, DefaultFramesEachSharedScene) {
  struct Want {
    const char* path;
    double surface, emitter, subject;  // the least fraction of the frame on each
  };
  // The boxes are square and the frame 4:3: with their full height in view (the light and the
  // floor), they fill 3/4 of it. The Mori backdrop ends below the top of the frame.
  const Want wants[] = {{"cornell-box-original/CornellBox-Original.obj", 0.7, 0.002, 0.05},
                        {"cornell-box-sphere/CornellBox-Sphere.obj", 0.7, 0.002, 0.05},
                        {"mori-knob/testObj.obj", 0.7, 0, 0.1},
                        {"sponza/sponza.obj", 0.95, 0, 0},
                        {"sibenik/sibenik.obj", 0.95, 0, 0}};
  for (const Want& w : wants) {
    const std::string obj = test::shared_dir() + "/scenes/" + w.path;
    TPDE_SKIP_WITHOUT_SHARED(obj);
    const Scene s = load_obj(obj).scene;
    const Camera c = default_camera(s);
    const Framing fr = frame_of(s, c);
    EXPECT_GE(fr.surface, w.surface) << w.path << ": " << format_camera(c);
    EXPECT_GE(fr.emitter, w.emitter) << w.path << ": the light out of view, " << format_camera(c);
    EXPECT_GE(fr.subject, w.subject) << w.path << ": " << format_camera(c);
    std::printf("%s: %.0f%% surfaces, %.1f%% emitters, %.0f%% subject\n", w.path, 100 * fr.surface, 100 * fr.emitter,
                100 * fr.subject);
  }
}
