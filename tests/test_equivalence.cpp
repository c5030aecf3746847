// CPU and OpenCL (PoCL in CI) run the same per-vertex function: they must agree on every
// vertex's hit count exactly and on its irradiance within kClRelTol relative, on analytic scenes,
// the bundled and the shared Cornell boxes and random triangle soups (one with cells taller than
// wide, frames.h); and both must agree with the brute-force oracle up to ties at the disc rim.
// Also: device selection and its errors, and the kernel build log on a broken kernel.
#include <gtest/gtest.h>

#include <cfloat>
#include <cstdlib>

#include "estimate_helper.h"
#include "estimate_vertex.h"
#include "testkit/scene_gen.h"
#include "trace/tracer.h"

using namespace tpde;

namespace {

// The two compilations round alike everywhere but in acos (the boundary correction), whose last
// bit OpenCL leaves to the device: a crossing's weight may differ by an ulp or two, and the sum of
// a vertex by as much relative to it.
constexpr double kClRelTol = 1e-7;
// Chunked rays sum each chunk in float and the chunks in float: the rounding of one more float
// addition per chunk, a few float epsilons relative.
constexpr double kChunkRelTol = 4 * FLT_EPSILON;

struct SceneCase {
  std::string name;
  std::function<std::string(const std::filesystem::path&)> make;  // returns OBJ path, "" to skip
  uint64_t photons;
  float radius_fraction;
  bool two_sided = false;   // estimate the back of every vertex too
  float cell_aspect = 0.f;  // the bucket cells' height / width (0: square)
};
void PrintTo(const SceneCase& c, std::ostream* os) {
  *os << c.name << " (" << c.photons << " photons, r = " << c.radius_fraction << " R"
      << (c.two_sided ? ", two-sided" : "") << ")";
}

std::vector<SceneCase> cases() {
  return {
      {"light_over_floor",
       [](const std::filesystem::path& d) {
         write_light_over_floor((d / "lf.obj").string(), LightOverFloor{});
         return (d / "lf.obj").string();
       },
       100000, 0.02f},
      {"furnace_six",
       [](const std::filesystem::path& d) {
         FurnaceBox fb;
         fb.six_meshes = true;
         write_furnace_box((d / "fb.obj").string(), fb);
         return (d / "fb.obj").string();
       },
       50000, 0.05f},
      {"bundled_cornell_box",
       [](const std::filesystem::path&) { return test::source_dir() + "/scenes/cornell-box.obj"; }, 50000, 0.02f},
      {"shared_cornell_sphere",
       [](const std::filesystem::path&) {
         std::string p = test::shared_dir() + "/scenes/cornell-box-sphere/CornellBox-Sphere.obj";
         return std::filesystem::exists(p) ? p : std::string();
       },
       50000, 0.02f},
      {"soup_a", [](const std::filesystem::path& d) { return test::write_soup(d, 60, 21); }, 30000, 0.03f},
      {"soup_a_two_sided", [](const std::filesystem::path& d) { return test::write_soup(d, 60, 21); }, 30000, 0.03f,
       true},
      {"reversed_floor_two_sided",
       [](const std::filesystem::path& d) {
         LightOverFloor lf;
         lf.floor_faces_down = true;
         write_light_over_floor((d / "lf.obj").string(), lf);
         return (d / "lf.obj").string();
       },
       100000, 0.02f, true},
      {"bundled_cornell_box_two_sided",
       [](const std::filesystem::path&) { return test::source_dir() + "/scenes/cornell-box.obj"; }, 50000, 0.02f, true},
      {"soup_b", [](const std::filesystem::path& d) { return test::write_soup(d, 25, 22); }, 30000, 0.08f},
      {"soup_a_two_sided_tall_cells", [](const std::filesystem::path& d) { return test::write_soup(d, 60, 21); }, 30000,
       0.03f, true, 3.f},
  };
}

class Equivalence : public ::testing::TestWithParam<SceneCase> {};

}  // namespace

TEST_P(Equivalence, CpuAndPoclAgreeAndMatchTheOracle) {
  TPDE_SKIP_WITHOUT_POCL();
  const SceneCase& c = GetParam();
  auto dir = test::scratch_dir("equiv-" + c.name);
  std::string path = c.make(dir);
  TPDE_SKIP_WITHOUT_SHARED(path);
  LoadResult lr = load_obj(path);
  const Scene& s = lr.scene;
  Tracer tracer(s);
  const Segments segs = test::trace_photons(tracer, c.photons, 3);
  SampleMesh m = build_sample_mesh(s);
  const float r = c.radius_fraction * s.radius, eps = plane_tolerance(r);
  auto cpu = make_cpu_estimator();
  auto cl = make_cl_estimator(DeviceSpec::parse("pocl"));
  test::BackendRun run;
  run.two_sided = c.two_sided;
  run.cell_aspect = c.cell_aspect;
  test::PerVertex a = test::run_backend(*cpu, s, m, segs, r, run);
  test::PerVertex b = test::run_backend(*cl, s, m, segs, r, run);
  long hits = 0, hits_back = 0;
  for (size_t v = 0; v < m.size(); ++v) {
    ASSERT_EQ(a.hits[v], b.hits[v]) << "vertex " << v;
    ASSERT_EQ(a.hits_back[v], b.hits_back[v]) << "vertex " << v;
    ASSERT_EQ(a.cand[v], b.cand[v]) << "vertex " << v;
    for (int k = 0; k < 3; ++k) {
      ASSERT_NEAR(a.sum[v][k], b.sum[v][k], kClRelTol * std::fabs(a.sum[v][k]) + 1e-30);
      ASSERT_NEAR(a.sum_back[v][k], b.sum_back[v][k], kClRelTol * std::fabs(a.sum_back[v][k]) + 1e-30);
      ASSERT_NEAR(a.sq[v][k], b.sq[v][k], 2 * kClRelTol * std::fabs(a.sq[v][k]) + 1e-30);
      ASSERT_NEAR(a.sq_back[v][k], b.sq_back[v][k], 2 * kClRelTol * std::fabs(a.sq_back[v][k]) + 1e-30);
    }
    hits += a.hits[v];
    hits_back += a.hits_back[v];
  }
  EXPECT_GT(hits + hits_back, 1000);
  if (c.two_sided)
    EXPECT_GT(hits_back, 100) << "the back path must be exercised";
  else
    EXPECT_EQ(hits_back, 0);
  // Both against the oracle, on up to 400 vertices spread over the mesh, on each side estimated.
  const size_t step = std::max<size_t>(1, m.size() / 400);
  for (size_t v = 0; v < m.size(); v += step)
    for (bool back : {false, true}) {
      if (back && !c.two_sided) continue;
      const oracle::VertexResult ref = test::oracle_at(m, v, segs, r, eps, 1e-6 * s.radius, back);
      const uint32_t got = back ? a.hits_back[v] : a.hits[v];
      ASSERT_LE(std::abs(int(got) - ref.hits), ref.ambiguous)
          << "vertex " << v << (back ? " back" : "") << " oracle " << ref.hits;
      for (int k = 0; k < 3; ++k)
        if (ref.ambiguous == 0) {
          ASSERT_NEAR((back ? a.sum_back : a.sum)[v][k], ref.sum[k], 1e-5 * ref.sum[k] + 1e-30);
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Scenes, Equivalence, ::testing::ValuesIn(cases()),
                         [](const auto& info) { return info.param.name; });

TEST(Equivalence, ChunkedRaysGiveTheSameCounts) {
  TPDE_SKIP_WITHOUT_POCL();
  const test::TracedSoup soup("chunks", 30, 5, 20000, 1);
  const Segments& segs = soup.segs;
  SampleMesh m = build_sample_mesh(soup.scene());
  const float r = 0.05f * soup.scene().radius;
  auto whole = make_cl_estimator(DeviceSpec::parse("pocl"));
  test::PerVertex a = test::run_backend(*whole, soup.scene(), m, segs, r);
  // A budget that holds the vertex data and about a third of the rays: three chunks or more.
  const size_t per_ray = 3 * sizeof(float4) + 3 * sizeof(float);
  const size_t fixed = whole->device_bytes() - test::stored_rays(soup.scene(), m, segs, r) * per_ray;
  const size_t budget = fixed + (whole->device_bytes() - fixed) / 3;
  auto chunked = make_cl_estimator(DeviceSpec::parse("pocl"), budget);
  test::PerVertex b = test::run_backend(*chunked, soup.scene(), m, segs, r);
  for (size_t v = 0; v < m.size(); ++v) {
    ASSERT_EQ(a.hits[v], b.hits[v]);
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(a.sum[v][k], b.sum[v][k], kChunkRelTol * std::fabs(a.sum[v][k]) + 1e-30);
  }
  EXPECT_LE(chunked->device_bytes(), budget);
  EXPECT_GT(whole->device_bytes(), chunked->device_bytes());
}

TEST(Devices, SelectionAndErrors) {
  TPDE_SKIP_WITHOUT_POCL();
  auto list = list_cl_devices();
  ASSERT_FALSE(list.empty());
  EXPECT_GT(list[0].compute_units, 0u);
  const auto pocl = make_cl_estimator(DeviceSpec::parse("pocl"));
  EXPECT_NE(pocl->name().find("Portable Computing Language"), std::string::npos);
  // PoCL is a CPU device: it takes the CPU path's tiles (256 where every compute unit gets 8 of
  // them, down to 64), not a GPU's 64.
  EXPECT_EQ(pocl->preferred_tile_size(size_t(1) << 30), 256u);
  EXPECT_EQ(pocl->preferred_tile_size(0), 64u);
  EXPECT_NO_THROW(make_cl_estimator(DeviceSpec::parse("opencl")));
  EXPECT_NO_THROW(make_cl_estimator(DeviceSpec::parse("opencl:0:0")));
  for (const char* bad : {"opencl:7:0", "opencl:0:9"}) {
    try {
      make_cl_estimator(DeviceSpec::parse(bad));
      FAIL() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("available: opencl:0:0"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(make_cl_estimator(DeviceSpec::parse("opencl:x")), std::invalid_argument);
}

TEST(Devices, KernelBuildFailurePrintsTheBuildLog) {
  TPDE_SKIP_WITHOUT_POCL();
  try {
    make_cl_estimator(DeviceSpec::parse("pocl"), 0,
                      "__kernel void estimate(__global float* x) { x[0] = undeclared_name; }");
    FAIL() << "a broken kernel built";
  } catch (const std::runtime_error& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find("kernel build failed"), std::string::npos) << msg;
    EXPECT_NE(msg.find("undeclared_name"), std::string::npos) << "the log names the culprit: " << msg;
  }
}

TEST(Equivalence, CorrectionsAgreeOnCpuAndPocl) {
  TPDE_SKIP_WITHOUT_POCL();
  auto dir = test::scratch_dir("equiv-corr");
  FurnaceBox fb;
  fb.six_meshes = true;
  write_furnace_box((dir / "b.obj").string(), fb);
  write_sphere_furnace((dir / "s.obj").string(), SphereFurnace{});
  for (const char* name : {"b.obj", "s.obj"}) {
    LoadResult lr = load_obj((dir / name).string());
    Tracer tracer(lr.scene);
    const Segments segs = test::trace_photons(tracer, 50000);
    SampleMesh m = build_sample_mesh(lr.scene);
    const float r = 0.1f;
    DiscClips clips = compute_disc_clips(tracer, m, r, 30.f);
    // The default corrections, and the direction sums (--sh).
    const uint32_t flags = TP_CONCAVE_FIX | TP_CONCAVE_NEAR | TP_BOUNDARY_FIX | TP_DIRECTIONS;
    auto cpu = make_cpu_estimator();
    auto cl = make_cl_estimator(DeviceSpec::parse("pocl"));
    test::PerVertex a = test::run_backend(*cpu, lr.scene, m, segs, r, {0, 64, true, flags, &clips});
    test::PerVertex b = test::run_backend(*cl, lr.scene, m, segs, r, {0, 64, true, flags, &clips});
    long hits = 0;
    double moments = 0;
    ASSERT_EQ(a.dir.size(), m.size());
    ASSERT_EQ(b.dir.size(), m.size());
    for (size_t v = 0; v < m.size(); ++v) {
      ASSERT_EQ(a.hits[v], b.hits[v]) << name << " vertex " << v;
      // Each direction term is a crossing's weight times a unit vector's component.
      for (size_t ax = 0; ax < 3; ++ax)
        for (size_t k = 0; k < 3; ++k) {
          ASSERT_NEAR(a.dir[v].m[ax][k], b.dir[v].m[ax][k], kClRelTol * std::fabs(a.sum[v][k]) + 1e-30);
          ASSERT_NEAR(a.dir_back[v].m[ax][k], b.dir_back[v].m[ax][k], kClRelTol * std::fabs(a.sum_back[v][k]) + 1e-30);
        }
      // The fit's first moments: each term is a crossing's weight times |q| / r <= 1, so their
      // rounding is bounded by the sum's.
      for (int k = 0; k < 3; ++k) {
        ASSERT_NEAR(a.sum[v][k], b.sum[v][k], kClRelTol * std::fabs(a.sum[v][k]) + 1e-30);
        ASSERT_NEAR(a.mom_u[v][k], b.mom_u[v][k], kClRelTol * std::fabs(a.sum[v][k]) + 1e-30);
        ASSERT_NEAR(a.mom_v[v][k], b.mom_v[v][k], kClRelTol * std::fabs(a.sum[v][k]) + 1e-30);
        moments += std::fabs(a.mom_u[v][k]) + std::fabs(a.mom_v[v][k]);
      }
      hits += a.hits[v];
    }
    EXPECT_GT(hits, 10000) << name;
    if (std::string(name) == "b.obj") {
      EXPECT_GT(moments, 0) << "the box's clipped discs must exercise the moments";
    }
  }
}

// --pretest plucker runs the Plücker pre-test before the exact test (kernels/estimate_vertex.h):
// on both devices it must leave every vertex's crossings, candidates and sums as they are, bit for
// bit, with the default corrections (clipped discs, both sides) on a generated box and sphere and
// the shared Cornell box.
TEST(Equivalence, PluckerPretestChangesNothing) {
  TPDE_SKIP_WITHOUT_POCL();
  const std::string cornell = test::shared_dir() + "/scenes/cornell-box-original/CornellBox-Original.obj";
  TPDE_SKIP_WITHOUT_SHARED(cornell);
  auto dir = test::scratch_dir("equiv-plucker");
  FurnaceBox fb;
  fb.six_meshes = true;
  write_furnace_box((dir / "b.obj").string(), fb);
  write_sphere_furnace((dir / "s.obj").string(), SphereFurnace{});
  auto cpu = make_cpu_estimator();
  auto cl = make_cl_estimator(DeviceSpec::parse("pocl"));
  for (const std::string& path : {(dir / "b.obj").string(), (dir / "s.obj").string(), cornell}) {
    LoadResult lr = load_obj(path);
    Tracer tracer(lr.scene);
    const Segments segs = test::trace_photons(tracer, 60000);
    SampleMesh m = build_sample_mesh(lr.scene);
    refine_max_edge(m, 0.05f * lr.scene.radius);
    const float r = 0.05f * lr.scene.radius;
    std::vector<uint8_t> two_sided(m.size(), 1);
    DiscClips clips = compute_disc_clips(tracer, m, std::vector<float>(m.size(), r), 30.f, two_sided);
    const uint32_t flags = TP_CONCAVE_FIX | TP_CONCAVE_NEAR | TP_BOUNDARY_FIX;
    for (Estimator* dev : {cpu.get(), cl.get()}) {
      test::PerVertex exact = test::run_backend(*dev, lr.scene, m, segs, r, {0, 64, false, flags, &clips});
      test::PerVertex pre = test::run_backend(*dev, lr.scene, m, segs, r, {0, 64, true, flags, &clips});
      long hits = 0;
      for (size_t v = 0; v < m.size(); ++v) {
        ASSERT_EQ(exact.hits[v], pre.hits[v]) << path << " on " << dev->name() << ", vertex " << v;
        ASSERT_EQ(exact.hits_back[v], pre.hits_back[v]) << path << " on " << dev->name() << ", vertex " << v;
        ASSERT_EQ(exact.cand[v], pre.cand[v]) << path << " on " << dev->name() << ", vertex " << v;
        for (int k = 0; k < 3; ++k) {
          ASSERT_EQ(exact.sum[v][k], pre.sum[v][k]) << path << " on " << dev->name() << ", vertex " << v;
          ASSERT_EQ(exact.sum_back[v][k], pre.sum_back[v][k]) << path << " on " << dev->name() << ", vertex " << v;
        }
        hits += exact.hits[v] + exact.hits_back[v];
      }
      EXPECT_GT(hits, 20000) << path << " on " << dev->name();
    }
  }
}
