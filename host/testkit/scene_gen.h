// Generators of scenes with known answers (and of the bundled Cornell box), written as OBJ + MTL
// so that tests and benchmarks exercise the same loader as users' files.
#pragma once
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace tpde {

using P3 = std::array<double, 3>;

// Accumulates groups of gridded quads and triangles; writes NAME.obj and NAME.mtl.
class ObjBuilder {
 public:
  void material(const std::string& name, P3 kd, P3 ke = {0, 0, 0});
  void material_line(const std::string& line);  // appended to the last material (Tf, d, map_Kd, ...)
  // From now on, quads get texture coordinates (0..repeats across each quad); 0 turns them off.
  void texcoords(double repeats) { uv_repeats_ = repeats; }
  void group(const std::string& name, const std::string& material);
  void comment(const std::string& text);  // a header comment line
  // Planar quad a b c d (counter-clockwise seen from its front) as an nu x nv grid of quads.
  void quad(P3 a, P3 b, P3 c, P3 d, int nu, int nv);
  // The same quad, wound so that its front faces `toward` (a point), or away from it.
  void quad_facing(P3 a, P3 b, P3 c, P3 d, int nu, int nv, P3 toward, bool away = false);
  void triangle_facing(P3 a, P3 b, P3 c, P3 toward);
  // An indexed triangle mesh with per-vertex normals, each face wound to face `toward`.
  void mesh(const std::vector<P3>& pos, const std::vector<P3>& nrm, std::vector<std::array<int, 3>> tris, P3 toward);
  void write(const std::string& obj_path) const;  // MTL beside it, same stem

 private:
  std::vector<std::string> mtl_, body_, header_;
  size_t vertices_ = 0, normals_ = 0, texcoords_ = 0;
  double uv_repeats_ = 0;
};

// The Cornell box of ../shared/facts/cornell-box.md (mm, y up), light lowered to y = 548.0 so that
// it does not coincide with the ceiling, surfaces gridded at about `cell` mm for sampling.
void write_cornell_box(const std::string& obj_path, double cell = 20.0);

// A black floor [-F/2, F/2]^2 at y = 0 (grid of res x res quads) under a square light of side a
// at height h, facing down, radiance L (one mesh each). Exact answer: Lambert's formula.
struct LightOverFloor {
  double floor_size = 2.0, light_size = 0.5, height = 0.5, radiance = 1.0;
  int res = 16;
  bool floor_faces_down = false;  // the floor wound the wrong way (its front faces away from the light)
};
void write_light_over_floor(const std::string& obj_path, const LightOverFloor& p);
// Its light, as a polygon for lambert_irradiance.
std::vector<P3> light_over_floor_polygon(const LightOverFloor& p);

// A black floor [-F/2, F/2]^2 at y = 0 and a black wall at x = -F/2 (height F/2, facing +x), one
// mesh each, gridded at F/res, under a square light of side a at height h centred at x = cx,
// facing down. Both meet at a crease where the irradiance changes steeply; nothing reflects, so
// Lambert's formula is exact on both.
struct LightBesideWall {
  double floor_size = 2.0, light_size = 0.5, height = 0.5, light_x = -0.5, radiance = 1.0;
  int res = 20;
};
void write_light_beside_wall(const std::string& obj_path, const LightBesideWall& p);
// Its light, as a polygon for lambert_irradiance.
std::vector<P3> light_beside_wall_polygon(const LightBesideWall& p);

// A closed cube of side `size` centred at the origin, every wall emitting Le with reflectance rho,
// fronts inward; one mesh or six. Exact answer: E = pi Le / (1 - rho) everywhere.
struct FurnaceBox {
  double size = 2.0, radiance = 1.0, reflectance = 0.5;
  int res = 8;
  bool six_meshes = false;
  bool fronts_outward = false;  // wound inside out: the inside is every wall's back
  unsigned reversed_walls = 0;  // bit k: wall k wound the other way (mixed winding)
  std::string mtl_extra;        // more MTL lines for the walls' material (e.g. "map_Kd t.png")
  double uv_repeats = 0;        // > 0: texture coordinates, the texture repeated this often per wall
};
void write_furnace_box(const std::string& obj_path, const FurnaceBox& p);

// An L-shaped room (three unit squares of floor, height 1) with every surface emitting Le with
// reflectance rho, fronts inward; its inner vertical edge is convex. One mesh or one per surface.
// Exact: E = pi Le / (1 - rho) everywhere.
struct LRoom {
  double radiance = 1.0, reflectance = 0.5;
  int res = 10;  // quads per unit length
  bool many_meshes = false;
};
void write_l_room(const std::string& obj_path, const LRoom& p);

// The inside of a sphere (radius 1, UV-tessellated, fronts inward) with uniform emission and
// reflectance: a smooth concave mesh (paper 3.6.1). Exact: E = pi Le / (1 - rho).
struct SphereFurnace {
  double radiance = 1.0, reflectance = 0.5;
  int rings = 24, segments = 48;
};
void write_sphere_furnace(const std::string& obj_path, const SphereFurnace& p);

// What a disc of radius r tangent to the inside of a unit sphere furnace measures, as a fraction
// of E, in the limit of fine facets: the disc lies outside the sphere, where the concave correction
// counts the photons that left the sphere through it. From a point rho from the disc's centre the
// sphere subtends a cone of half-angle asin(1 / sqrt(1 + rho^2)) leaning atan(rho) from the
// normal, a projected solid angle of pi (1 + rho^2)^(-3/2); its mean over the disc is this.
inline double sphere_furnace_disc_fraction(double r) { return 2 * (1 - 1 / std::sqrt(1 + r * r)) / (r * r); }

// Small black squares (side `square`, grid n x n at spacing `spacing`, facing up, one mesh each)
// under a square light of side 1 at height 1 facing down (paper figure 19). Exact: Lambert.
struct SmallSquares {
  double square = 0.04, spacing = 0.25, radiance = 1.0;
  int n = 5;
};
void write_small_squares(const std::string& obj_path, const SmallSquares& p);

// A black floor (2 x 2, res x res quads) under a square light (side 0.5 at height 1) with a black
// square occluder (side `occluder`) hovering at `gap` above the floor (paper figures 17-18).
// Exact: Lambert's formula for the part of the light the occluder does not hide.
struct LowOccluder {
  double occluder = 0.6, gap = 0.01, radiance = 1.0, light = 0.5, height = 1.0, floor = 2.0;
  int res = 40;
};
void write_low_occluder(const std::string& obj_path, const LowOccluder& p);
// Exact irradiance at floor point (x, 0, z) of that scene.
double low_occluder_irradiance(const LowOccluder& p, double x, double z);

// The throughput scene at the paper's figure-15 scale: a 20 x 8 x 20 room lit by four ceiling
// panels, holding `boxes` boxes of sizes spread log-uniformly over 0.05 .. 3 units (each its own
// mesh, gridded in proportion to its size), about 47,000 sample vertices with the defaults.
struct BigRoom {
  int boxes = 240;
  unsigned seed = 7;
};
void write_big_room(const std::string& obj_path, const BigRoom& p);

// A furnished meeting room as real files model one (units: cm, y up): a 1400 x 300 x 1000 room
// whose floor, walls and ceiling are two triangles each, two 300 x 300 lamps just under the
// ceiling facing down, and `tables` tables, each with `chairs_per_side` chairs along both long
// sides. Every table and chair is one mesh of many small closed parts (a top or seat and a back
// as boxes, legs as cylinders of `segments` sides) whose legs end in caps lying face-down
// exactly on the floor plane (coplanar with it, opposite normals), and a cabinet stands against
// a wall. No exact answer: the reference path tracer measures it (bench/real_accuracy.sh).
struct FurnishedRoom {
  int tables = 2, chairs_per_side = 4, segments = 16;
};
void write_furnished_room(const std::string& obj_path, const FurnishedRoom& p);

// Open scenes for the distant lights: a black floor [-F/2, F/2]^2 at y = 0 (res x res quads,
// facing up) and a black square of side `square` hovering at `height`, facing down, no emitter.
// Under a sky of radiance L the floor's exact irradiance is pi L minus Lambert's formula for the
// square (the sky it hides); under a sun, E_sun cos(theta) outside the square's shadow, 0 in its umbra.
struct SquareOverFloor {
  double floor_size = 2.0, square = 0.5, height = 0.5;
  int res = 20;
};
void write_square_over_floor(const std::string& obj_path, const SquareOverFloor& p);

// Light over a black floor (as LightOverFloor, light at `light_height`) with a pane of glass of
// side `pane` at `pane_height` between them, facing up, its material from `pane_mtl` (MTL lines
// after newmtl, e.g. "Kd 0 0 0\nTf 0.5 0.5 0.5\nillum 6"). The pane covers every line from the
// light to the floor's discs: the floor sees Lambert's formula times the pane's transmission.
struct PaneUnderLight {
  double floor_size = 2.0, light_size = 0.5, light_height = 1.0, pane = 1.6, pane_height = 0.5, radiance = 1.0;
  int res = 16, pane_res = 8;
  bool pane_faces_light = true;  // false: its front faces the floor
  std::string pane_mtl = "Kd 0 0 0\nTf 0.5 0.5 0.5\nillum 6";
};
void write_pane_under_light(const std::string& obj_path, const PaneUnderLight& p);

// The mean of Lambert's formula over a horizontal disc facing up (centre x, radius r): what the
// disc estimator measures exactly, so no smoothing bias enters a comparison with it.
double disc_average_lambert(const std::vector<P3>& polygon, P3 x, double r, double L);

// Exact direct irradiance at x (normal n) from a Lambertian polygon of radiance L (Lambert's
// formula, polygon clipped to the half-space above x's tangent plane). Double precision.
double lambert_irradiance(const std::vector<P3>& polygon, P3 x, P3 n, double L);

// The mean of Lambert's formula over a disc of radius r in the floor plane y = 0 (centre x, normal
// +y): what the disc estimator measures exactly, so no smoothing bias enters a comparison.
double lambert_floor_disc_average(const std::vector<P3>& polygon, P3 x, double r, double L);

}  // namespace tpde
