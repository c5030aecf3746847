// Nothing the user had is lost (issue 12): outputs that name an input or each other are refused
// before any work; outputs are committed together, so a failure at the last one keeps every earlier
// result; devices and pipes are written through instead of being replaced by a regular file; long
// file names work; a camera Embree cannot trace is refused before the PLY is touched.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;
namespace fs = std::filesystem;

namespace {

// A light over a floor in `dir`, and the start of a quick command line for it.
std::string scene_in(const fs::path& dir) {
  write_light_over_floor((dir / "lf.obj").string(), LightOverFloor{});
  return "--device cpu -q --photons 2000 " + (dir / "lf.obj").string();
}

// Every file in `dir` and its contents.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) m[e.path().filename().string()] = test::slurp(e.path());
  return m;
}

// A character device (1, minor) of our own at `own` where we may make and open one (as root, so
// that a regression replaces it and not the system's), else the system's `fallback`.
std::string private_device(const fs::path& own, unsigned minor, const std::string& fallback) {
  if (mknod(own.c_str(), S_IFCHR | 0666, makedev(1, minor)) != 0) return fallback;
  const int fd = open(own.c_str(), O_WRONLY);  // a nodev mount refuses it
  if (fd < 0) return fs::remove(own), fallback;
  close(fd);
  return own.string();
}

// The names of the files that differ between two snapshots (added, removed or changed).
std::string changed(const std::map<std::string, std::string>& a, const std::map<std::string, std::string>& b) {
  std::string out;
  for (const auto& [name, text] : a)
    if (!b.count(name) || b.at(name) != text) out += " " + name;
  for (const auto& [name, text] : b)
    if (!a.count(name)) out += " " + name;
  return out;
}

}  // namespace

// `-o` naming the scene (or its MTL) would overwrite it with the PLY, and `-o x --stats x` would
// replace the PLY with the JSON, so both are refused. Links, relative paths and files that do not
// exist yet are caught too.
TEST(Outputs, AliasesOfInputsOrOfEachOtherAreRefusedBeforeWork) {
  auto dir = test::scratch_dir("alias");
  const std::string base = scene_in(dir);
  fs::create_symlink(dir / "lf.obj", dir / "link.ply");  // links with a mesh output's extension
  fs::create_hard_link(dir / "lf.mtl", dir / "hard.ply");
  fs::create_directories(dir / "sub");
  const auto before = snapshot(dir);
  const std::string d = dir.string();
  const std::pair<std::string, std::string> cases[] = {
      {"-o " + d + "/lf.obj", "unknown extension"},  // no writer writes .obj or .mtl
      {"-o " + d + "/lf.mtl", "unknown extension"},
      {"-o " + d + "/link.ply", "is the input"},
      {"-o " + d + "/hard.ply", "is the input"},
      {"-o " + d + "/x.ply --stats " + d + "/sub/../lf.obj", "is the input"},
      {"-o " + d + "/x.ply --stats " + d + "/x.ply", "names the same file as --output"},
      {"-o " + d + "/x --image " + d + "/sub/../x", "names the same file as --output"},
      {"-o " + d + "/a.ply --stats " + d + "/lf.obj", "is the input"},
      {"-o " + d + "/sub", "is a folder"},
      {"-o " + d + "/a.ply --stats " + d + "/missing/s.json", "does not exist"},
  };
  for (const auto& [args, words] : cases) {
    const test::CliOutcome r = test::run_cli(base + " " + args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.output;
    EXPECT_NE(r.output.find(words), std::string::npos) << args << ": " << r.output;
  }
  EXPECT_EQ(changed(snapshot(dir), before), "") << "a refused run changed these files";
  // From another folder, a relative path to the scene is the scene too.
  const int st =
      std::system(("cd " + d + "/sub && " + TPDE_CLI + " " + base + " --stats ../lf.obj 2>/dev/null").c_str());
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 2) << st;
  EXPECT_EQ(changed(snapshot(dir), before), "");
}

// Renaming the PLY into place before the stats and the PNG are written would lose the earlier PLY
// at a failure of the last output. /dev/full fails every write: the stats fail at the commit,
// after the PLY and the PNG are complete, and neither may replace its earlier version.
TEST(Outputs, AFailureAtTheLastOutputKeepsEveryEarlierResult) {
  auto dir = test::scratch_dir("commit");
  const std::string base = scene_in(dir);
  const fs::path own = dir.parent_path() / (dir.filename().string() + "-full");
  const std::string full = private_device(own, 7, "/dev/full");
  struct stat st;
  if (stat(full.c_str(), &st) != 0 || !S_ISCHR(st.st_mode)) GTEST_SKIP() << "no full device";
  test::write_file(dir / "old.ply", "earlier ply");
  test::write_file(dir / "old.png", "earlier png");
  const auto before = snapshot(dir);
  const test::CliOutcome r = test::run_cli(base + " -o " + (dir / "old.ply").string() + " --image " +
                                           (dir / "old.png").string() + " --size 32x24 --stats " + full);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find(full + ": write failed"), std::string::npos) << r.output;
  fs::remove(own);
  EXPECT_EQ(changed(snapshot(dir), before), "") << "an earlier result was replaced, or a temporary was left";
}

// `-o` onto a device node or a pipe must not replace it with a regular file (as root, `-o
// /dev/null` would replace /dev/null): such targets are written through.
TEST(Outputs, DevicesAndPipesAreWrittenThrough) {
  auto dir = test::scratch_dir("devices");
  const std::string base = scene_in(dir);
  // /dev/null itself only where we cannot make our own (and then cannot replace it either).
  const std::string null = private_device(dir / "null", 3, "/dev/null");
  const fs::path fifo = dir / "stats.fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  // Holding a writer end open: the reader gets EOF only when we close it, even if the pipe were
  // replaced instead of written (so a failure cannot hang the test).
  const int hold = open(fifo.c_str(), O_RDWR);
  ASSERT_GE(hold, 0);
  std::string json;
  std::thread reader([&] { json = test::slurp(fifo); });
  const test::CliOutcome r = test::run_cli(base + " -o " + null + " --stats " + fifo.string());
  close(hold);
  reader.join();
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(json.find("\"photons\": 2000"), std::string::npos) << json;
  struct stat st;
  ASSERT_EQ(stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the pipe was replaced";
  ASSERT_EQ(stat(null.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "the device node was replaced";
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

// A legal 244-character file name was refused: the temporary's name was longer than NAME_MAX.
TEST(Outputs, LongFileNamesWork) {
  auto dir = test::scratch_dir("long");
  const std::string base = scene_in(dir);
  const fs::path out = dir / (std::string(244, 'a') + ".ply");  // 248 characters, NAME_MAX is 255
  const fs::path stats = dir / (std::string(250, 'b') + ".json");
  const test::CliOutcome r = test::run_cli(base + " -o " + out.string() + " --stats " + stats.string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(out));
  EXPECT_TRUE(fs::exists(stats));
}

// --camera with its eye at 1e20 would abort inside Embree after the PLY is replaced, so it is
// refused before any work.
TEST(Outputs, ACameraEmbreeCannotTraceIsRefusedBeforeWork) {
  auto dir = test::scratch_dir("camera");
  const std::string base = scene_in(dir);
  test::write_file(dir / "old.ply", "earlier ply");
  const test::CliOutcome r = test::run_cli(base + " -o " + (dir / "old.ply").string() + " --image " +
                                           (dir / "c.png").string() + " --camera \"1e20,0,0;0,0,0;0,1,0;40\"");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--camera: the eye must lie within 1e18"), std::string::npos) << r.output;
  EXPECT_EQ(test::slurp(dir / "old.ply"), "earlier ply");
  EXPECT_FALSE(fs::exists(dir / "c.png"));
}
