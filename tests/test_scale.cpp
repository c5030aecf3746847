// Scale invariance: a scene and its copy scaled by k give the same answer. For k a power of two
// float arithmetic scales exactly, so every decision (clips, back sides, refinement, contact
// splits) must come out the same and the output be the same bit for bit: any absolute tolerance
// breaks that. For k = 10^3 and 10^-3 the scaled file rounds its coordinates differently, so
// the answers may differ by rounding only: with the mesh as loaded, to 1e-4 of the maximum. With
// the refinement, a few decisions sitting at their thresholds flip on that rounding; the vertices
// made after them take other indices, and with them other shadow-ray streams (keyed by vertex),
// so the later rounds' splits near shadow edges differ as another seed's would there. The meshes
// then agree within 2% in size (measured on CornellBox-Original at 10^5 photons: 8,380 and 8,217
// vertices at 10^-3 and 10^3 against 8,217) and the irradiance where users look differs by no more
// than another seed's does, the most a partial other realisation can (measured: 0.13 and 0.001 of
// it; 0.03 and 0.001 with the local-linear fit, whose decisions flipped less).
#include <gtest/gtest.h>

#include <charconv>
#include <fstream>
#include <sstream>

#include <tpde/load.h>
#include <tpde/solution.h>

#include "common/vec.h"
#include "reference/surface_points.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

// `obj` with every vertex position times k, written into `dir` beside copies of its MTL files.
std::string scaled_copy(const std::filesystem::path& obj, double k, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  for (const auto& e : std::filesystem::directory_iterator(obj.parent_path()))
    if (e.path().extension() == ".mtl")
      std::filesystem::copy_file(e.path(), dir / e.path().filename(),
                                 std::filesystem::copy_options::overwrite_existing);
  std::ifstream in(obj);
  std::ostringstream out;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string tag;
    words >> tag;
    if (tag != "v") {
      out << line << "\n";
      continue;
    }
    out << "v";
    for (int c = 0; c < 3; ++c) {
      double x = 0;
      words >> x;
      char buf[32];
      *std::to_chars(buf, buf + sizeof buf, x * k).ptr = '\0';
      out << " " << buf;
    }
    out << "\n";
  }
  const auto path = dir / obj.filename();
  test::write_file(path, out.str());
  return path.string();
}

Solution run(const std::string& obj, Refine refine, uint64_t seed = 1) {
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.photons = 100000;
  o.refine = refine;
  o.seed = seed;
  return solve(load_obj(obj).scene, o);
}

// The red irradiance a render shows at each point (positions relative to `offset`, the base
// scene's), read from a result mesh of the scene scaled by k, whose offset is `mesh_offset`.
std::vector<double> seen_at(const std::vector<SurfaceSample>& pts, const std::array<double, 3>& offset, double k,
                            const Solution& sol, const std::array<double, 3>& mesh_offset) {
  const MeshLocator loc(sol.mesh, mesh_offset);
  const std::array<double, 3> scaled_offset{k * offset[0], k * offset[1], k * offset[2]};
  std::vector<double> e(pts.size(), 0.0);
  for (size_t i = 0; i < pts.size(); ++i) {
    const float3 p{float(k * pts[i].pos.x), float(k * pts[i].pos.y), float(k * pts[i].pos.z)};
    const MeshLocator::Location l = loc.locate(p, scaled_offset, pts[i].normal);
    EXPECT_TRUE(l.found) << i;
    if (l.found) e[i] = interpolate_irradiance(sol, l, pts[i].normal);
  }
  return e;
}

double mean_abs_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (size_t i = 0; i < a.size(); ++i) d += std::fabs(a[i] - b[i]);
  return d / double(a.size());
}

double max_channel(const Solution& s) {
  double m = 0;
  for (const auto& e : s.irradiance) m = std::max({m, e[0], e[1], e[2]});
  return m;
}

void expect_same_bit_for_bit(const std::filesystem::path& obj, const std::string& name) {
  const auto dir = test::scratch_dir(name);
  const Solution base = run(obj.string(), Refine::Auto);
  for (const double k : {0x1p-10, 0x1p10}) {
    const Solution s = run(scaled_copy(obj, k, dir / std::to_string(k)), Refine::Auto);
    ASSERT_EQ(s.mesh.size(), base.mesh.size()) << "x" << k;
    EXPECT_EQ(s.mesh.tris, base.mesh.tris) << "x" << k;
    EXPECT_EQ(s.irradiance, base.irradiance) << "x" << k;
    EXPECT_EQ(s.irradiance_back, base.irradiance_back) << "x" << k;
    EXPECT_EQ(s.two_sided, base.two_sided) << "x" << k;
    for (size_t v = 0; v < s.mesh.size(); v += 97) EXPECT_EQ(s.mesh.pos[v].x, float(base.mesh.pos[v].x * k)) << v;
  }
}

void expect_same_to_rounding(const std::filesystem::path& obj, const std::string& name) {
  const auto dir = test::scratch_dir(name);
  const Solution base = run(obj.string(), Refine::None);
  const double top = max_channel(base);
  for (const double k : {1e-3, 1e3}) {
    const Solution s = run(scaled_copy(obj, k, dir / std::to_string(k)), Refine::None);
    ASSERT_EQ(s.mesh.size(), base.mesh.size()) << "x" << k;
    double worst = 0;
    for (size_t v = 0; v < s.mesh.size(); ++v)
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(s.irradiance[v][c] - base.irradiance[v][c]));
    EXPECT_LE(worst, 1e-4 * top) << "x" << k;
  }
}

}  // namespace

TEST(Scale, PowerOfTwoScalesGiveTheSameResultBitForBit) {
  const auto dir = test::scratch_dir("scale-occluder");
  write_low_occluder((dir / "occluder.obj").string(), LowOccluder{});
  expect_same_bit_for_bit(dir / "occluder.obj", "scale-occluder-2");
}

TEST(Scale, DecimalScalesAgreeToRounding) {
  const auto dir = test::scratch_dir("scale-occluder-10");
  write_low_occluder((dir / "occluder.obj").string(), LowOccluder{});
  expect_same_to_rounding(dir / "occluder.obj", "scale-occluder-10k");
}

TEST(Scale, CornellBoxOriginalAtEveryScale) {
  const std::string obj = test::shared_dir() + "/scenes/cornell-box-original/CornellBox-Original.obj";
  TPDE_SKIP_WITHOUT_SHARED(obj);
  expect_same_bit_for_bit(obj, "scale-cornell-2");
  expect_same_to_rounding(obj, "scale-cornell-10");
}

TEST(Scale, DecimalScalesRefineAlikeWithinAnotherSeedsDifference) {
  const std::string obj = test::shared_dir() + "/scenes/cornell-box-original/CornellBox-Original.obj";
  TPDE_SKIP_WITHOUT_SHARED(obj);
  const auto dir = test::scratch_dir("scale-cornell-refined");
  const Scene base_scene = load_obj(obj).scene;
  const Solution base = run(obj, Refine::Auto);
  std::vector<SurfaceSample> pts;
  for (const SurfaceSample& p : random_surface_points(base_scene, 3000, 7))
    if (base_scene.meshes[base_scene.triangles[p.tri].mesh].name != "light") pts.push_back(p);
  const std::vector<double> e = seen_at(pts, base_scene.offset, 1.0, base, base_scene.offset);
  const double noise =
      mean_abs_difference(e, seen_at(pts, base_scene.offset, 1.0, run(obj, Refine::Auto, 2), base_scene.offset));
  for (const double k : {1e-3, 1e3}) {
    const std::string scaled = scaled_copy(obj, k, dir / std::to_string(k));
    const Scene scene = load_obj(scaled).scene;
    const Solution s = run(scaled, Refine::Auto);
    const double d = mean_abs_difference(e, seen_at(pts, base_scene.offset, k, s, scene.offset));
    std::printf("x%g: %zu vertices against %zu; mean |difference| at %zu points %.2e, another seed's %.2e\n", k,
                s.mesh.size(), base.mesh.size(), pts.size(), d, noise);
    EXPECT_LE(std::fabs(double(s.mesh.size()) - double(base.mesh.size())), 0.02 * double(base.mesh.size())) << "x" << k;
    EXPECT_LE(d, noise) << "x" << k;
  }
}
