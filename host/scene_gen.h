// Generators of scenes with known answers (and of the bundled Cornell box), written as OBJ + MTL
// so that tests and benchmarks exercise the same loader as users' files.
#pragma once
#include <array>
#include <string>
#include <vector>

namespace tpde {

using P3 = std::array<double, 3>;

// Accumulates groups of gridded quads and triangles; writes NAME.obj and NAME.mtl.
class ObjBuilder {
 public:
  void material(const std::string& name, P3 kd, P3 ke = {0, 0, 0});
  void group(const std::string& name, const std::string& material);
  // Planar quad a b c d (counter-clockwise seen from its front) as an nu x nv grid of quads.
  void quad(P3 a, P3 b, P3 c, P3 d, int nu, int nv);
  // The same quad, wound so that its front faces `toward` (a point), or away from it.
  void quad_facing(P3 a, P3 b, P3 c, P3 d, int nu, int nv, P3 toward, bool away = false);
  void write(const std::string& obj_path) const;  // MTL beside it, same stem

 private:
  std::vector<std::string> mtl_, body_;
  size_t vertices_ = 0;
};

// The Cornell box of ../shared/facts/cornell-box.md (mm, y up), light lowered to y = 548.0 so that
// it does not coincide with the ceiling, surfaces gridded at about `cell` mm for sampling.
void write_cornell_box(const std::string& obj_path, double cell = 20.0);

// A black floor [-F/2, F/2]^2 at y = 0 (grid of res x res quads) under a square light of side a
// at height h, facing down, radiance L (one mesh each). Exact answer: Lambert's formula.
struct LightOverFloor {
  double floor_size = 2.0, light_size = 0.5, height = 0.5, radiance = 1.0;
  int res = 16;
};
void write_light_over_floor(const std::string& obj_path, const LightOverFloor& p);

// A closed cube of side `size` centred at the origin, every wall emitting Le with reflectance rho,
// fronts inward; one mesh or six. Exact answer: E = pi Le / (1 - rho) everywhere.
struct FurnaceBox {
  double size = 2.0, radiance = 1.0, reflectance = 0.5;
  int res = 8;
  bool six_meshes = false;
};
void write_furnace_box(const std::string& obj_path, const FurnaceBox& p);

// Exact direct irradiance at x (normal n) from a Lambertian polygon of radiance L (Lambert's
// formula, polygon clipped to the half-space above x's tangent plane). Double precision.
double lambert_irradiance(const std::vector<P3>& polygon, P3 x, P3 n, double L);

}  // namespace tpde
