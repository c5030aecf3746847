// The two builds of the hot host loops (common/isa_clones.h: the frames' footprint extents, the
// tiles' pairing, the buckets' slabs and cells, the texture sums), each called explicitly through
// the test hook where the CPU runs AVX2, give the same bytes: the frames, entries, cell mask and
// bucket arrays they build, the vertices' texture averages, and a whole solve's results.
#include <gtest/gtest.h>
#include <stb/stb_image_write.h>

#include <cstring>
#include <random>
#include <vector>

#include <tpde/solution.h>

#include "common/isa_clones.h"
#include "estimate/buckets.h"
#include "estimate/disc_clip.h"
#include "estimate/frames.h"
#include "estimate/tiles.h"
#include "estimate_helper.h"
#include "scene/texture.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

#define TPDE_SKIP_WITHOUT_AVX2()                                                                        \
  do {                                                                                                  \
    if (!isa::avx2_supported())                                                                         \
      GTEST_SKIP() << "this CPU does not run AVX2: only the baseline build of the loops runs here, so " \
                      "there is no second build to compare";                                            \
  } while (0)

// Forces a build for one scope, and gives the CPU its choice back after it.
struct ForceBuild {
  explicit ForceBuild(isa::Build b) { isa::test_hook_force(b); }
  ~ForceBuild() { isa::test_hook_force(isa::Build::Cpu); }
};

template <class V>
bool same_bytes(const V& a, const V& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0);
}

// What the frames, the pairing and the bucket build make of one pass, as the solve runs them
// (DiscEstimator), under one build.
struct Built {
  BucketFrames frames;
  Tiles tiles;
  CellMask mask;
  RayBuckets buckets;
};

Built build(isa::Build b, const Scene& s, const SampleMesh& m, const DiscClips& clips, const Segments& segs, float r) {
  const ForceBuild force(b);
  EXPECT_EQ(isa::use_avx2(), b == isa::Build::Avx2);
  Built out;
  out.tiles = make_tiles(m, 64, clips, clips.radii);
  BucketParams bp;
  bp.radius = r;
  bp.scene_radius = s.radius;
  bp.expected_rays = segs.size();
  out.frames = make_frames(out.tiles.vpos, out.tiles.vnrm, out.tiles.vside, out.tiles.vrad, bp);
  pair_tiles(out.tiles, out.frames, out.mask);
  BucketScratch scratch;
  build_buckets(segs, s.face_normals(), out.frames, &out.mask, 3, out.buckets, scratch);
  return out;
}

void expect_same(const Built& a, const Built& b) {
  EXPECT_TRUE(same_bytes(a.frames.patches, b.frames.patches)) << "the frames' sub-patches (patch_extents)";
  EXPECT_EQ(a.frames.cells, b.frames.cells);
  EXPECT_TRUE(same_bytes(a.tiles.all_entry_start, b.tiles.all_entry_start)) << "the tiles' entries (tile_entries)";
  EXPECT_TRUE(same_bytes(a.tiles.all_entries, b.tiles.all_entries)) << "the tiles' entries (tile_entries)";
  EXPECT_TRUE(same_bytes(a.mask, b.mask)) << "the cell mask (tile_entries)";
  const RayBuckets &p = a.buckets, &q = b.buckets;
  EXPECT_EQ(p.count, q.count) << "copies stored (slabs_of_segments, cells_of_copies)";
  EXPECT_EQ(p.dropped, q.dropped);
  EXPECT_TRUE(same_bytes(p.cell_start, q.cell_start)) << "the cell table";
  for (auto f : {&RayBuckets::ox, &RayBuckets::oy, &RayBuckets::oz, &RayBuckets::dx, &RayBuckets::dy, &RayBuckets::dz,
                 &RayBuckets::t1, &RayBuckets::t2, &RayBuckets::w})
    EXPECT_TRUE(same_bytes(p.*f, q.*f)) << "the copies' floats";
  EXPECT_TRUE(same_bytes(p.mesh, q.mesh) && same_bytes(p.origin, q.origin)) << "the copies' meshes and origins";
}

// A furnace box of 1-unit quads (which the refinement splits) whose walls carry a random 37 x 23
// texture repeated 3 times: every face's texture sums (midpoint_sums) run, on several mip levels.
std::string textured_box(const std::filesystem::path& dir) {
  std::mt19937 g(5);
  std::vector<uint8_t> rgb(37 * 23 * 3);
  for (uint8_t& c : rgb) c = uint8_t(g() & 0xFF);
  EXPECT_NE(stbi_write_png((dir / "noise.png").string().c_str(), 37, 23, 3, rgb.data(), 37 * 3), 0);
  FurnaceBox fb;
  fb.res = 2;
  fb.reflectance = 0.6;
  fb.mtl_extra = "map_Kd noise.png";
  fb.uv_repeats = 3;
  write_furnace_box((dir / "box.obj").string(), fb);
  return (dir / "box.obj").string();
}

}  // namespace

// The soup's own mesh with clipped discs (its creases' sectors in the pairing's footprints) and
// 2,000 random points with whole discs, one- and two-sided.
TEST(IsaClones, FramesTilesAndBucketsAreTheSameBytesInBothBuilds) {
  TPDE_SKIP_WITHOUT_AVX2();
  const test::TracedSoup soup("isa-clones", 60, 11, 40000, 3);
  const Scene& s = soup.scene();
  const float r = 0.05f * s.radius;
  const SampleMesh mesh = build_sample_mesh(s), points = test::random_points(2000, 4, 1.f);
  for (bool two_sided : {false, true}) {
    SCOPED_TRACE(two_sided ? "two-sided" : "one-sided");
    const std::vector<uint8_t> sides(mesh.size(), two_sided);
    const DiscClips clipped = compute_disc_clips(soup.tracer, mesh, r, 30.f, sides);
    const DiscClips whole = whole_discs(points, r, std::vector<uint8_t>(points.size(), two_sided));
    for (const auto& [m, clips] : {std::pair{&mesh, &clipped}, std::pair{&points, &whole}}) {
      const Built base = build(isa::Build::Baseline, s, *m, *clips, soup.segs, r);
      const Built avx2 = build(isa::Build::Avx2, s, *m, *clips, soup.segs, r);
      ASSERT_GT(base.buckets.count, 10000u);
      ASSERT_GT(base.tiles.all_entries.size(), 100u);
      expect_same(base, avx2);
    }
  }
}

TEST(IsaClones, TextureAveragesAndAWholeSolveAreTheSameBytesInBothBuilds) {
  TPDE_SKIP_WITHOUT_AVX2();
  auto dir = test::scratch_dir("isa-clones-texture");
  const LoadResult lr = load_obj(textured_box(dir));
  const SampleMesh m = build_sample_mesh(lr.scene);
  std::vector<std::array<float, 3>> rho[2];
  Solution sol[2];
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.photons = 50000;
  o.refine = Refine::Auto;
  for (int k = 0; k < 2; ++k) {
    const ForceBuild force(k ? isa::Build::Avx2 : isa::Build::Baseline);
    rho[k] = vertex_reflectance(lr.scene, m);
    sol[k] = solve(lr.scene, o);
  }
  EXPECT_TRUE(same_bytes(rho[0], rho[1])) << "the vertices' texture averages (midpoint_sums)";
  ASSERT_EQ(sol[0].mesh.size(), sol[1].mesh.size());
  EXPECT_GT(sol[0].stats.refined_vertices, 0u);
  EXPECT_TRUE(same_bytes(sol[0].irradiance, sol[1].irradiance));
  EXPECT_TRUE(same_bytes(sol[0].irradiance_back, sol[1].irradiance_back));
  EXPECT_TRUE(same_bytes(sol[0].radiosity, sol[1].radiosity));
  EXPECT_TRUE(same_bytes(sol[0].hits, sol[1].hits));
}
