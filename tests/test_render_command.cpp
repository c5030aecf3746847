// `tpde-cl render` (issue 17): a saved result, PLY or glTF, rendered again without solving. On an
// untextured scene without glass the re-render is the solve's own image, byte for byte (the
// exposure and the file's camera travel in the result); a file that is not a result is refused.
#include <gtest/gtest.h>

#include "testkit/scene_gen.h"
#include "test_util.h"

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
  const auto exr = test::run_cli("render " + d + "/r.ply -q --size 32x24 --image " + d + "/c.exr --camera "
                                 "\"278,273,-600;278,273,0;0,1,0;50\"");
  ASSERT_EQ(exr.status, 0) << exr.output;
  EXPECT_EQ(test::slurp(dir / "c.exr").substr(0, 4), std::string("\x76\x2f\x31\x01", 4));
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
