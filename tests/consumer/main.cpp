// Uses the installed library as a user would: writes a small scene (a square light of radiance 1,
// side 0.5, at height 0.5 over a black 2 x 2 floor), solves it on the CPU and checks the brightest
// floor vertex against Lambert's formula under the light's centre, 0.752 (loosely: this checks
// the install and linking, not accuracy). Only public headers are available here.
#include <tpde/tpde.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

int main() {
  auto dir = std::filesystem::temp_directory_path() / "tpde-consumer";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "lf.mtl") << "newmtl floor\nKd 0 0 0\nnewmtl lamp\nKd 0 0 0\nKe 1 1 1\n";
  std::ofstream obj(dir / "lf.obj");
  obj << "mtllib lf.mtl\ng floor\nusemtl floor\n";
  const int n = 16;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) obj << "v " << -1 + 2.0 * i / n << " 0 " << -1 + 2.0 * j / n << "\n";
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i + 1;
      obj << "f " << a << " " << a + n + 1 << " " << a + n + 2 << " " << a + 1 << "\n";
    }
  obj << "g lamp\nusemtl lamp\nv -0.25 0.5 -0.25\nv 0.25 0.5 -0.25\nv 0.25 0.5 0.25\nv -0.25 0.5 0.25\nf -4 -3 -2 -1\n";
  obj.close();
  tpde::LoadResult lr = tpde::load_obj((dir / "lf.obj").string());
  tpde::Options o;
  o.device = tpde::DeviceSpec::parse("cpu");
  o.photons = 200000;
  o.radius = 0.05f;
  tpde::Solution s = tpde::solve(lr.scene, o);
  double best = 0;
  for (size_t v = 0; v < s.mesh.size(); ++v)
    if (s.mesh.material[v] == 0) best = std::max(best, s.irradiance[v][0]);
  std::printf("consumer %s: %zu vertices, max floor irradiance %.3f (Lambert under the centre: 0.752)\n", TPDE_VERSION,
              s.mesh.size(), best);
  return std::fabs(best - 0.752) < 0.1 ? 0 : 1;
}
