// `tpde-cl render`: a saved result, PLY or glTF, rendered again without solving. On an untextured
// scene, glass included, the re-render is the solve's own image (the camera, the image's exposure
// and each vertex's transmittance travel in the result); a file that is not a result is refused.
#include <gtest/gtest.h>

#include <tpde/output.h>

#include <climits>

#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

TEST(RenderCommand, ReproducesTheSolvesImage) {
  auto dir = test::scratch_dir("render-again");
  write_cornell_box((dir / "cb.obj").string(), 100.0);
  const std::string d = dir.string();
  for (const char* ext : {".ply", ".glb", ".gltf"}) {
    const auto solve = test::run_cli("--device cpu --photons 20000 -q --size 64x48 " + d + "/cb.obj -o " + d + "/r" +
                                     ext + " --image " + d + "/a.png");
    ASSERT_EQ(solve.status, 0) << solve.output;
    const auto again = test::run_cli("render " + d + "/r" + ext + " --size 64x48 --image " + d + "/b.png");
    ASSERT_EQ(again.status, 0) << again.output;
    EXPECT_NE(again.output.find("--camera \""), std::string::npos) << again.output;
    EXPECT_EQ(test::slurp(dir / "a.png"), test::slurp(dir / "b.png")) << ext;
  }
  // EXR, and a camera of one's own.
  const auto exr = test::run_cli("render " + d + "/r.ply -q --size 32x24 --image " + d +
                                 "/c.exr --camera "
                                 "\"278,273,-600;278,273,0;0,1,0;50\"");
  ASSERT_EQ(exr.status, 0) << exr.output;
  EXPECT_EQ(test::slurp(dir / "c.exr").substr(0, 4), std::string("\x76\x2f\x31\x01", 4));
}

// The number of pixels in which two 8-bit renders of the same size differ.
size_t pixels_differing(const Image& a, const Image& b) {
  size_t n = 0;
  for (size_t i = 0; i + 2 < a.rgb.size() && a.rgb.size() == b.rgb.size(); i += 3)
    n += a.rgb[i] != b.rgb[i] || a.rgb[i + 1] != b.rgb[i + 1] || a.rgb[i + 2] != b.rgb[i + 2];
  return a.rgb.size() == b.rgb.size() ? n : SIZE_MAX;
}

// A tinted pane of thin glass standing on a lit floor, seen from in front: the re-render sees the
// floor through the pane, tinted, as the solve's image does. glTF keeps the solve's positions
// exactly, so its re-render is the same image; a PLY holds world coordinates as floats, which
// can move a silhouette by a pixel.
TEST(RenderCommand, SeesThroughGlassAsTheSolveDid) {
  auto dir = test::scratch_dir("render-glass");
  test::write_file(dir / "g.mtl",
                   "newmtl floor\nKd 0.8 0.8 0.8\nnewmtl lamp\nKd 0 0 0\nKe 5 5 5\n"
                   "newmtl glass\nKd 0.2 0.2 0.2\nTf 0.3 0.6 0.9\nillum 4\n");
  test::write_file(dir / "g.obj",
                   "mtllib g.mtl\n# tpde-camera eye 0 0.5 2.2 target 0 0.25 0 up 0 1 0 fov 50\n"
                   "v -1 0 -1\nv -1 0 1\nv 1 0 1\nv 1 0 -1\n"
                   "v -0.3 1.5 -0.3\nv 0.3 1.5 -0.3\nv 0.3 1.5 0.3\nv -0.3 1.5 0.3\n"
                   "v -0.5 0 0.3\nv 0.5 0 0.3\nv 0.5 0.8 0.3\nv -0.5 0.8 0.3\n"
                   "usemtl floor\nf 1 2 3 4\nusemtl lamp\nf 5 6 7 8\nusemtl glass\nf 9 10 11 12\n");
  const std::string d = dir.string();
  for (const char* ext : {".glb", ".ply"}) {
    const auto solve = test::run_cli("--device cpu --photons 20000 -q --size 80x60 " + d + "/g.obj -o " + d + "/r" +
                                     ext + " --image " + d + "/a.png");
    ASSERT_EQ(solve.status, 0) << solve.output;
    const auto again = test::run_cli("render " + d + "/r" + ext + " --size 80x60 -q --image " + d + "/b.png");
    ASSERT_EQ(again.status, 0) << again.output;
    if (std::string(ext) == ".glb") {
      EXPECT_EQ(test::slurp(dir / "a.png"), test::slurp(dir / "b.png")) << ext;
    }
    // The result read back: the pane is glass of the MTL's transmittance, the floor opaque.
    const SavedResult r = read_result(d + "/r" + ext);
    ASSERT_GE(r.scene.materials.size(), 2u) << ext;
    EXPECT_EQ(r.scene.materials[1].transmit, (std::array<float, 3>{0.3f, 0.6f, 0.9f})) << ext;
    EXPECT_GT(r.image_exposure, 0.0) << ext;
    ASSERT_TRUE(r.scene.camera.has_value()) << ext;
    // The same image from the read-back result; with the pane made opaque, the view through it changes.
    RenderOptions o;
    o.width = 80, o.height = 60, o.exposure = r.image_exposure;
    const Image kept = render_image(r.scene, r.solution, o);
    SavedResult opaque = r;
    for (Material& m : opaque.scene.materials) m.transmit = {0.f, 0.f, 0.f};
    const Image blind = render_image(opaque.scene, opaque.solution, o);
    EXPECT_GT(pixels_differing(kept, blind), 200u) << ext;  // the pane covers about a fifth of the frame
  }
}

TEST(RenderCommand, RefusesWhatIsNotAResult) {
  auto dir = test::scratch_dir("render-bad");
  write_cornell_box((dir / "cb.obj").string(), 100.0);
  const std::string d = dir.string();
  const auto obj = test::run_cli("render " + d + "/cb.obj --image " + d + "/x.png");
  EXPECT_EQ(obj.status, 1) << obj.output;
  EXPECT_NE(obj.output.find("tpde-cl: " + d + "/cb.obj: not a readable result PLY"), std::string::npos) << obj.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
  EXPECT_EQ(test::run_cli("render " + d + "/cb.obj --image " + d + "/x.jpg").status, 2);
  EXPECT_EQ(test::run_cli("render " + d + "/cb.obj").status, 2);  // --image is required
  const auto typo = test::run_cli("render " + d + "/cb.obj --imgae x.png");
  EXPECT_EQ(typo.status, 2);
  EXPECT_NE(typo.output.find("did you mean --image?"), std::string::npos) << typo.output;
}
