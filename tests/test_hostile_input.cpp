// Scene files built to be misread (issue 12): what tinyobjloader or float arithmetic would get
// silently wrong or crash on is either read right or refused naming the file and line. Polygons
// of more than 255 corners, vertices no face uses, numbers beyond the float range, MTL values
// tinyobjloader reads as 0, inputs that are pipes or never end, CR-only line endings.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fstream>
#include <future>
#include <sstream>
#include <thread>

#include <tpde/load.h>
#include <tpde/solution.h>

#include "scene/text_file.h"
#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

const char* kMtl = "newmtl lamp\nKd 0 0 0\nKe 1 1 1\nnewmtl w\nKd 0.5 0.5 0.5\n";

// Expects load_obj to throw an InputError naming `file` (a suffix of the path) and `line`.
void expect_refused(const std::string& obj, const std::string& needle, const std::string& file, long line) {
  try {
    load_obj(obj);
    ADD_FAILURE() << "no error for " << obj << " (expected " << needle << ")";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(needle), std::string::npos) << what;
    EXPECT_NE(what.find(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": "), std::string::npos)
        << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

// A 2 x 2 floor at y = 0 (material w) and, at y = 0.5, a regular n-gon light facing down
// (material lamp); then one more triangle after the polygon, whose indices must still be read right.
std::string polygon_scene(int n) {
  std::ostringstream o;
  o << "mtllib m.mtl\nusemtl w\nv -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nf 1 4 3 2\nusemtl lamp\n";
  for (int k = 0; k < n; ++k)
    o << "v " << 0.3 * std::cos(2 * M_PI * k / n) << " 0.5 " << 0.3 * std::sin(2 * M_PI * k / n) << "\n";
  o << "f";
  for (int k = 0; k < n; ++k) o << " " << 5 + k;
  o << "\nusemtl w\nv 0.9 0.1 0.9\nv 0.95 0.1 0.9\nv 0.9 0.1 0.95\nf -3 -1 -2\n";
  return o.str();
}

// The floor corners' irradiance, summed, and what Lambert's formula gives for the n-gon.
std::pair<double, double> floor_corners(const Scene& scene, const Solution& s, int n) {
  std::vector<P3> gon;
  for (int k = 0; k < n; ++k) gon.push_back({0.3 * std::cos(2 * M_PI * k / n), 0.5, 0.3 * std::sin(2 * M_PI * k / n)});
  double got = 0, want = 0;
  for (size_t v = 0; v < s.mesh.size(); ++v) {
    const P3 x{s.mesh.pos[v].x + scene.offset[0], s.mesh.pos[v].y + scene.offset[1], s.mesh.pos[v].z + scene.offset[2]};
    if (std::fabs(x[1]) > 1e-6 || std::fabs(std::fabs(x[0]) - 1) > 1e-6) continue;  // the floor's corners
    got += s.irradiance[v][0];
    want += lambert_irradiance(gon, x, {0, 1, 0}, 1.0);
  }
  return {got, want};
}

}  // namespace

// tinyobjloader keeps a face's corner count in an unsigned char: 300 corners read as 44, and
// every later face took the wrong indices (a 300-gon light gave E = 0 everywhere).
TEST(HostileInput, PolygonsOfAnyCornerCountAreFannedWhole) {
  auto dir = test::scratch_dir("bigpoly");
  test::write_file(dir / "m.mtl", kMtl);
  for (int n : {255, 256, 300, 1000}) {
    LoadResult lr = load_obj(test::write_file(dir / ("p" + std::to_string(n) + ".obj"), polygon_scene(n)));
    const Scene& s = lr.scene;
    ASSERT_EQ(s.triangles.size(), size_t(2 + (n - 2) + 1)) << n << " corners";
    size_t lamp = 0;
    for (const Triangle& t : s.triangles) lamp += s.materials[t.material].emits();
    EXPECT_EQ(lamp, size_t(n - 2)) << n;
    bool after = false;  // the triangle after the polygon, with its own three vertices
    for (const Triangle& t : s.triangles) {
      auto at = [&](int k, double x, double z) {
        return std::fabs(s.positions[t.v[k]].x + s.offset[0] - x) < 1e-6 &&
               std::fabs(s.positions[t.v[k]].y + s.offset[1] - 0.1) < 1e-6 &&
               std::fabs(s.positions[t.v[k]].z + s.offset[2] - z) < 1e-6;
      };
      after |= at(0, 0.9, 0.9) && at(1, 0.9, 0.95) && at(2, 0.95, 0.9);
    }
    EXPECT_TRUE(after) << n << " corners: the face after the polygon reads other vertices";
    Options o;
    o.device = DeviceSpec::parse("cpu");
    o.photons = 50000;  // about 200 crossings over the four corners: 30% is 4 standard deviations
    o.radius = 0.15f;
    const auto [got, want] = floor_corners(s, solve(s, o), n);
    EXPECT_NEAR(got, want, 0.3 * want) << n << " corners: the light's power must reach the floor";
  }
}

// An unreferenced vertex far away must not set the scene's centre, radius and plane tolerance
// (every E would read 0, even with --radius 0.1): the scene holds only what the faces use.
TEST(HostileInput, VerticesNoFaceUsesChangeNothing) {
  auto dir = test::scratch_dir("unused");
  test::write_file(dir / "m.mtl", kMtl);
  const std::string base = polygon_scene(4);
  const Scene a = load_obj(test::write_file(dir / "a.obj", base)).scene;
  const Scene b = load_obj(test::write_file(dir / "b.obj", base + "v -7e30 3 3\nv 1e6 0 0\nv 3e38 0 0\n")).scene;
  EXPECT_EQ(a.offset, b.offset);
  EXPECT_EQ(a.radius, b.radius);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.photons = 20000;
  o.radius = 0.1f;
  const Solution sa = solve(a, o), sb = solve(b, o);
  EXPECT_GT(floor_corners(a, sa, 4).first, 0.0);
  EXPECT_EQ(sa.irradiance, sb.irradiance);
}

// `v 1e39` (finite as a double, not as a float), `vn 1e39` and a floor at +-1e20 aborted inside
// Embree (SIGABRT): refused with the line. A large but float-sized normal is just a direction.
TEST(HostileInput, NumbersFloatsOrEmbreeCannotHoldNameTheLine) {
  auto dir = test::scratch_dir("bignum");
  test::write_file(dir / "m.mtl", kMtl);
  const std::string tri = "usemtl lamp\nv 0 0 0\nv 1 0 0\nv 0 1 0\n";
  expect_refused(test::write_file(dir / "v.obj", "mtllib m.mtl\n" + tri + "v 1e39 0 0\nf 1 2 3\n"),
                 "does not fit a float", "v.obj", 6);
  expect_refused(test::write_file(dir / "vn.obj", "mtllib m.mtl\n" + tri + "vn 0 -1e39 0\nf 1//1 2//1 3//1\n"),
                 "does not fit a float", "vn.obj", 6);
  expect_refused(
      test::write_file(dir / "floor.obj", "mtllib m.mtl\n" + tri +
                                              "f 1 2 3\nusemtl w\n"
                                              "v -1e20 -1 -1e20\nv 1e20 -1 -1e20\nv 1e20 -1 1e20\nf 4 6 5\n"),
      "beyond the 1e17", "floor.obj", 8);
  expect_refused(
      test::write_file(dir / "tiny.obj", "mtllib m.mtl\nusemtl lamp\nv 0 0 0\nv 1e-19 0 0\nv 0 1e-19 0\nf 1 2 3\n"),
      "less than 1e-18", "tiny.obj", 0);
  LoadResult big_n =
      load_obj(test::write_file(dir / "n.obj", "mtllib m.mtl\n" + tri + "vn 0 0 1e30\nf 1//1 2//1 3//1\n"));
  EXPECT_EQ(big_n.scene.normals.at(0).z, 1.f);
  // A camera comment standing where rays cannot start is ignored with a warning naming its line.
  LoadResult cam = load_obj(test::write_file(
      dir / "cam.obj", "mtllib m.mtl\n# tpde-camera eye 1e20 0 0 target 0 0 0 up 0 1 0 fov 40\n" + tri + "f 1 2 3\n"));
  EXPECT_FALSE(cam.scene.camera.has_value());
  ASSERT_FALSE(cam.warnings.empty());
  EXPECT_NE(cam.warnings.back().find("cam.obj:2: tpde-camera comment ignored"), std::string::npos)
      << cam.warnings.back();
}

// tinyobjloader reads `Ke 1 nan 1`, `Ke inf 1 1` and `Kd nan` as 0, `Kd 0.5` as (0.5, 0, 0); `Ke 3e38`
// gave infinite radiosity. Each is refused naming the MTL line, and the one-number form is grey.
TEST(HostileInput, MtlNumbersAreReadAsTheFormatDefinesOrRefused) {
  auto dir = test::scratch_dir("mtlnum");
  const std::string obj = "mtllib x.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl lamp\nf 1 2 3\n";
  const std::pair<const char*, const char*> bad[] = {{"Ke 1 nan 1", "non-finite"},
                                                     {"Ke inf 1 1", "non-finite"},
                                                     {"Kd nan", "non-finite"},
                                                     {"Kd 0.5 0.5", "1 or 3 numbers"},
                                                     {"Kd spectral sun.rfl", "1 or 3 numbers"},
                                                     {"Ke 3e38 3e38 3e38", "Ke must be"},
                                                     {"Ke 1e-40", "Ke must be"},
                                                     {"Kd 1.5", "Kd must lie"},
                                                     {"Kd 0.5 0.5 0.5 0.5", "1 or 3 numbers"}};
  int i = 0;
  for (const auto& [line, needle] : bad) {
    const auto sub = dir / std::to_string(i++);
    std::filesystem::create_directories(sub);
    test::write_file(sub / "x.mtl", std::string("# a comment\nnewmtl lamp\nKd 0.2 0.2 0.2\nKe 1 1 1\n") + line + "\n");
    expect_refused(test::write_file(sub / "s.obj", obj), needle, "x.mtl", 5);
  }
  test::write_file(dir / "x.mtl", "newmtl lamp\nKd 0.25\nKe 2\n");
  const Scene s = load_obj(test::write_file(dir / "grey.obj", obj)).scene;
  EXPECT_EQ(s.materials.at(0).kd, (std::array<float, 3>{0.25f, 0.25f, 0.25f}));
  EXPECT_EQ(s.materials.at(0).ke, (std::array<float, 3>{2.f, 2.f, 2.f}));
}

// Named pipes hung and process substitutions failed because the file was opened several times:
// every input is read once. A second open of a pipe would block; the watchdog turns that into a
// failure (and unblocks it with an empty writer).
TEST(HostileInput, ScenesAndMaterialsCanBeNamedPipes) {
  auto dir = test::scratch_dir("fifo");
  const auto obj = dir / "s.obj", mtl = dir / "m.mtl";
  ASSERT_EQ(mkfifo(obj.c_str(), 0600), 0);
  ASSERT_EQ(mkfifo(mtl.c_str(), 0600), 0);
  auto feed = [](std::filesystem::path p, std::string text) {
    std::ofstream(p, std::ios::binary) << text;  // blocks until the reader opens it
  };
  std::thread a(feed, obj, "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl lamp\nf 1 2 3\n");
  std::thread b(feed, mtl, std::string(kMtl));
  auto load = std::async(std::launch::async, [&] { return load_obj(obj.string()); });
  if (load.wait_for(std::chrono::seconds(20)) == std::future_status::timeout) {
    ADD_FAILURE() << "the loader opened a pipe twice";
    for (const auto& p : {obj, mtl}) close(open(p.c_str(), O_WRONLY | O_NONBLOCK));
  }
  a.join();
  b.join();
  const LoadResult lr = load.get();
  EXPECT_EQ(lr.scene.triangles.size(), 1u);
  EXPECT_EQ(lr.scene.emitter_count(), 1u);
  EXPECT_EQ(lr.inputs, (std::vector<std::string>{obj.string(), mtl.string()}));
}

// Writes `block` into a new named pipe until the reader goes away.
class EndlessPipe {
 public:
  EndlessPipe(const std::filesystem::path& p, std::string block) : path_(p) {
    std::signal(SIGPIPE, SIG_IGN);  // the writer outlives the reader
    if (mkfifo(p.c_str(), 0600) != 0) throw std::runtime_error("mkfifo failed");
    writer_ = std::thread([this, block] {
      const int fd = open(path_.c_str(), O_WRONLY);
      while (write(fd, block.data(), block.size()) > 0) {
      }
      close(fd);
    });
  }
  ~EndlessPipe() { writer_.join(); }  // the reader has closed: the next write fails with EPIPE

 private:
  std::filesystem::path path_;
  std::thread writer_;
};

// `tpde-cl <(cat scene.obj)` failed: the file was opened several times. A process substitution is
// read once like any pipe (its MTL named by an absolute path, since /dev/fd has no neighbours).
TEST(HostileInput, ProcessSubstitutionIsReadOnce) {
  auto dir = test::scratch_dir("procsub");
  test::write_file(dir / "m.mtl", kMtl);
  test::write_file(dir / "s.obj", "mtllib " + (dir / "m.mtl").string() +
                                      "\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl lamp\nf 1 2 3\nusemtl w\nf 1 3 2\n");
  const std::string cmd = "bash -c '" + std::string(TPDE_CLI) + " --device cpu -q --photons 1000 <(cat " +
                          (dir / "s.obj").string() + ") -o " + (dir / "out.ply").string() + "' 2>&1";
  const int st = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << st;
  EXPECT_TRUE(std::filesystem::exists(dir / "out.ply"));
}

// An MTL named /dev/zero, a line that never ends, a pipe that never ends: errors, not unbounded
// memory (text_file.h caps lines at 1 MiB and files at 2 GiB; the test lowers the size cap).
TEST(HostileInput, EndlessInputsStopAtTheCaps) {
  auto dir = test::scratch_dir("endless");
  expect_refused(test::write_file(dir / "z.obj", "mtllib /dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), "NUL byte",
                 "/dev/zero", 1);
  {
    EndlessPipe pipe(dir / "line.mtl", std::string(4096, 'K'));
    expect_refused(test::write_file(dir / "l.obj", "mtllib line.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
                   "line longer than 1048576", "line.mtl", 1);
  }
  EndlessPipe pipe(dir / "endless.obj", std::string(4096, '\n'));
  TextLimits small;
  small.max_bytes = 1 << 20;
  try {
    read_text_file((dir / "endless.obj").string(), small);
    ADD_FAILURE() << "an endless pipe was read to its end";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("more than the 1048576 bytes"), std::string::npos) << e.what();
  }
}

// CR-only line endings (classic Mac) read like LF, and line numbers count them.
TEST(HostileInput, CrOnlyLineEndingsReadLikeLf) {
  auto dir = test::scratch_dir("cr");
  test::write_file(dir / "m.mtl", "newmtl lamp\rKd 0 0 0\rKe 1 1 1\r");
  const Scene s =
      load_obj(test::write_file(dir / "cr.obj", "mtllib m.mtl\rv 0 0 0\rv 1 0 0\rv 0 1 0\rusemtl lamp\rf 1 2 3\r"))
          .scene;
  EXPECT_EQ(s.triangles.size(), 1u);
  EXPECT_EQ(s.emitter_count(), 1u);
  expect_refused(test::write_file(dir / "bad.obj", "mtllib m.mtl\rv 0 0 0\rv 1 0 0\rv 0 1 0\rusemtl lamp\rf 1 2 7\r"),
                 "out of range", "bad.obj", 6);
}
