// Uses the installed library: generates a scene, solves it on the CPU and checks the answer
// under the light against Lambert's formula (loosely: this checks linking, not accuracy).
#include <tpde/tpde.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

int main() {
  auto dir = std::filesystem::temp_directory_path() / "tpde-consumer";
  std::filesystem::create_directories(dir);
  tpde::write_light_over_floor((dir / "lf.obj").string(), tpde::LightOverFloor{});
  tpde::LoadResult lr = tpde::load_obj((dir / "lf.obj").string());
  tpde::Options o;
  o.device = "cpu";
  o.photons = 200000;
  o.radius = 0.05f;
  tpde::Solution s = tpde::solve(lr.scene, o);
  double best = 0;
  for (size_t v = 0; v < s.mesh.size(); ++v) best = std::max(best, s.irradiance[v][0]);
  std::printf("consumer: %zu vertices, max irradiance %.3f (Lambert under the centre: 0.752)\n", s.mesh.size(), best);
  return std::fabs(best - 0.752) < 0.1 ? 0 : 1;
}
