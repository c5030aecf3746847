// Scene generators and Lambert's polygon-irradiance formula.
#include "testkit/scene_gen.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "output/atomic_file.h"

namespace tpde {
namespace {

P3 sub(P3 a, P3 b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
P3 add(P3 a, P3 b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
P3 mul(P3 a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double dot(P3 a, P3 b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
P3 cross(P3 a, P3 b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
P3 unit(P3 a) { return mul(a, 1.0 / std::sqrt(dot(a, a))); }

std::string fmt3(const char* key, P3 v) {
  std::ostringstream s;
  s << std::setprecision(10) << key << ' ' << v[0] << ' ' << v[1] << ' ' << v[2];
  return s.str();
}

}  // namespace

void ObjBuilder::material(const std::string& name, P3 kd, P3 ke) {
  mtl_.push_back("newmtl " + name);
  mtl_.push_back(fmt3("Kd", kd));
  mtl_.push_back(fmt3("Ke", ke));
  mtl_.push_back("");
}

void ObjBuilder::material_line(const std::string& line) {
  mtl_.insert(mtl_.end() - 1, line);  // before the blank line that ends the material
}

void ObjBuilder::comment(const std::string& text) { header_.push_back("# " + text); }

void ObjBuilder::group(const std::string& name, const std::string& material) {
  body_.push_back("g " + name);
  body_.push_back("usemtl " + material);
}

void ObjBuilder::quad(P3 a, P3 b, P3 c, P3 d, int nu, int nv) {
  const size_t base = vertices_ + 1, tbase = texcoords_ + 1;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      double s = double(i) / nu, t = double(j) / nv;
      P3 p = add(add(mul(a, (1 - s) * (1 - t)), mul(b, s * (1 - t))), add(mul(c, s * t), mul(d, (1 - s) * t)));
      body_.push_back(fmt3("v", p));
      ++vertices_;
      if (uv_repeats_ > 0) {
        std::ostringstream vt;
        vt << std::setprecision(10) << "vt " << s * uv_repeats_ << ' ' << t * uv_repeats_;
        body_.push_back(vt.str());
        ++texcoords_;
      }
    }
  auto corner = [&](size_t k) {
    return uv_repeats_ > 0 ? std::to_string(base + k) + "/" + std::to_string(tbase + k) : std::to_string(base + k);
  };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      size_t v00 = j * (nu + 1) + i, v10 = v00 + 1, v01 = v00 + nu + 1, v11 = v01 + 1;
      body_.push_back("f " + corner(v00) + " " + corner(v10) + " " + corner(v11) + " " + corner(v01));
    }
}

void ObjBuilder::quad_facing(P3 a, P3 b, P3 c, P3 d, int nu, int nv, P3 toward, bool away) {
  P3 n = cross(sub(b, a), sub(d, a));
  P3 centre = mul(add(add(a, b), add(c, d)), 0.25);
  bool front = dot(n, sub(toward, centre)) > 0;
  if (front != away)
    quad(a, b, c, d, nu, nv);
  else
    quad(a, d, c, b, nv, nu);
}

void ObjBuilder::triangle_facing(P3 a, P3 b, P3 c, P3 toward) {
  P3 n = cross(sub(b, a), sub(c, a));
  P3 centre = mul(add(add(a, b), c), 1.0 / 3);
  if (dot(n, sub(toward, centre)) < 0) std::swap(b, c);
  for (P3 p : {a, b, c}) body_.push_back(fmt3("v", p));
  body_.push_back("f -3 -2 -1");
  vertices_ += 3;
}

void ObjBuilder::mesh(const std::vector<P3>& pos, const std::vector<P3>& nrm, std::vector<std::array<int, 3>> tris,
                      P3 toward) {
  const size_t base = vertices_ + 1, nbase = normals_ + 1;
  for (const P3& q : pos) body_.push_back(fmt3("v", q));
  for (const P3& q : nrm) body_.push_back(fmt3("vn", q));
  vertices_ += pos.size();
  normals_ += nrm.size();
  for (auto& t : tris) {
    P3 n = cross(sub(pos[t[1]], pos[t[0]]), sub(pos[t[2]], pos[t[0]]));
    if (dot(n, sub(toward, pos[t[0]])) < 0) std::swap(t[1], t[2]);
    std::string f = "f";
    for (int k : t) f += " " + std::to_string(base + k) + "//" + std::to_string(nbase + k);
    body_.push_back(f);
  }
}

void ObjBuilder::write(const std::string& obj_path) const {
  namespace fs = std::filesystem;
  fs::path p(obj_path);
  fs::path mtl = p;
  mtl.replace_extension(".mtl");
  write_atomically(mtl.string(), [&](std::ostream& o) {
    o << "# written by tpde-scene\n";
    for (const auto& l : mtl_) o << l << "\n";
  });
  write_atomically(p.string(), [&](std::ostream& o) {
    o << "# written by tpde-scene\n";
    for (const auto& l : header_) o << l << "\n";
    o << "mtllib " << mtl.filename().string() << "\n";
    for (const auto& l : body_) o << l << "\n";
  });
}

void write_cornell_box(const std::string& obj_path, double cell) {
  ObjBuilder b;
  b.material("white", {0.725, 0.71, 0.68});
  b.material("red", {0.63, 0.065, 0.05});
  b.material("green", {0.14, 0.45, 0.091});
  b.material("light", {0.78, 0.78, 0.78}, {17, 12, 4});
  const P3 inside{278, 274.4, 279.6};
  auto grid = [&](P3 a, P3 b2, P3 d) {
    int nu = std::max(1, int(std::ceil(std::sqrt(dot(sub(b2, a), sub(b2, a))) / cell)));
    int nv = std::max(1, int(std::ceil(std::sqrt(dot(sub(d, a), sub(d, a))) / cell)));
    return std::make_pair(nu, nv);
  };
  auto wall = [&](const char* name, const char* mat, P3 a, P3 bb, P3 c, P3 d, P3 toward, bool away) {
    b.group(name, mat);
    auto [nu, nv] = grid(a, bb, d);
    b.quad_facing(a, bb, c, d, nu, nv, toward, away);
  };
  wall("floor", "white", {552.8, 0, 0}, {0, 0, 0}, {0, 0, 559.2}, {549.6, 0, 559.2}, inside, false);
  wall("ceiling", "white", {556, 548.8, 0}, {556, 548.8, 559.2}, {0, 548.8, 559.2}, {0, 548.8, 0}, inside, false);
  wall("back_wall", "white", {549.6, 0, 559.2}, {0, 0, 559.2}, {0, 548.8, 559.2}, {556, 548.8, 559.2}, inside, false);
  wall("right_wall", "green", {0, 0, 559.2}, {0, 0, 0}, {0, 548.8, 0}, {0, 548.8, 559.2}, inside, false);
  wall("left_wall", "red", {552.8, 0, 0}, {549.6, 0, 559.2}, {556, 548.8, 559.2}, {556, 548.8, 0}, inside, false);
  wall("light", "light", {343, 548.0, 227}, {343, 548.0, 332}, {213, 548.0, 332}, {213, 548.0, 227}, {278, 0, 279.6},
       false);
  auto block = [&](const char* name, std::vector<std::array<double, 2>> top, double h) {
    P3 c{0, h / 2, 0};
    for (auto& t : top) c[0] += t[0] / 4, c[2] += t[1] / 4;
    b.group(std::string(name) + "_top", "white");
    auto [nu, nv] = grid({top[0][0], h, top[0][1]}, {top[1][0], h, top[1][1]}, {top[3][0], h, top[3][1]});
    b.quad_facing({top[0][0], h, top[0][1]}, {top[1][0], h, top[1][1]}, {top[2][0], h, top[2][1]},
                  {top[3][0], h, top[3][1]}, nu, nv, c, true);
    b.group(std::string(name) + "_sides", "white");
    for (int k = 0; k < 4; ++k) {
      auto p = top[k], q = top[(k + 1) % 4];
      P3 a{p[0], 0, p[1]}, bb{q[0], 0, q[1]}, cc{q[0], h, q[1]}, d{p[0], h, p[1]};
      auto [su, sv] = grid(a, bb, d);
      b.quad_facing(a, bb, cc, d, su, sv, c, true);
    }
  };
  block("short_block", {{130, 65}, {82, 225}, {240, 272}, {290, 114}}, 165);
  block("tall_block", {{423, 247}, {265, 296}, {314, 456}, {472, 406}}, 330);
  b.comment("tpde-camera eye 278 273 -800 target 278 273 0 up 0 1 0 fov 39.3");
  b.write(obj_path);
}

void write_light_over_floor(const std::string& obj_path, const LightOverFloor& p) {
  ObjBuilder b;
  b.material("black", {0, 0, 0});
  b.material("light", {0, 0, 0}, {p.radiance, p.radiance, p.radiance});
  const double F = p.floor_size / 2, a = p.light_size / 2, h = p.height;
  b.group("floor", "black");
  b.quad_facing({-F, 0, -F}, {F, 0, -F}, {F, 0, F}, {-F, 0, F}, p.res, p.res, {0, 1, 0}, p.floor_faces_down);
  b.group("light", "light");
  b.quad_facing({-a, h, -a}, {a, h, -a}, {a, h, a}, {-a, h, a}, 1, 1, {0, 0, 0});
  b.write(obj_path);
}

void write_light_beside_wall(const std::string& obj_path, const LightBesideWall& p) {
  ObjBuilder b;
  b.material("black", {0, 0, 0});
  b.material("light", {0, 0, 0}, {p.radiance, p.radiance, p.radiance});
  const double F = p.floor_size / 2;
  b.group("floor", "black");
  b.quad_facing({-F, 0, -F}, {F, 0, -F}, {F, 0, F}, {-F, 0, F}, p.res, p.res, {0, 1, 0});
  b.group("wall", "black");
  b.quad_facing({-F, 0, -F}, {-F, F, -F}, {-F, F, F}, {-F, 0, F}, p.res / 2, p.res, {0, 0, 0});
  b.group("light", "light");
  const std::vector<P3> l = light_beside_wall_polygon(p);
  b.quad_facing(l[0], l[1], l[2], l[3], 1, 1, {p.light_x, 0, 0});
  b.write(obj_path);
}

std::vector<P3> light_over_floor_polygon(const LightOverFloor& p) {
  const double a = p.light_size / 2, h = p.height;
  return {{-a, h, -a}, {-a, h, a}, {a, h, a}, {a, h, -a}};
}

std::vector<P3> light_beside_wall_polygon(const LightBesideWall& p) {
  const double a = p.light_size / 2, x = p.light_x, h = p.height;
  return {{x - a, h, -a}, {x - a, h, a}, {x + a, h, a}, {x + a, h, -a}};
}

void write_furnace_box(const std::string& obj_path, const FurnaceBox& p) {
  ObjBuilder b;
  const double L = p.radiance;
  b.material("wall", {p.reflectance, p.reflectance, p.reflectance}, {L, L, L});
  if (!p.mtl_extra.empty()) b.material_line(p.mtl_extra);
  b.texcoords(p.uv_repeats);
  const double s = p.size / 2;
  const P3 o{0, 0, 0};
  // Six faces of the cube, each given by its four corners.
  const P3 c[8] = {{-s, -s, -s}, {s, -s, -s}, {s, s, -s}, {-s, s, -s}, {-s, -s, s}, {s, -s, s}, {s, s, s}, {-s, s, s}};
  const int f[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {3, 2, 6, 7}, {0, 3, 7, 4}, {1, 2, 6, 5}};
  const char* names[6] = {"back", "front", "bottom", "top", "left", "right"};
  if (!p.six_meshes) b.group("box", "wall");
  for (int k = 0; k < 6; ++k) {
    if (p.six_meshes) b.group(names[k], "wall");
    b.quad_facing(c[f[k][0]], c[f[k][1]], c[f[k][2]], c[f[k][3]], p.res, p.res, o,
                  p.fronts_outward != bool(p.reversed_walls >> k & 1u));
  }
  b.write(obj_path);
}

void write_l_room(const std::string& obj_path, const LRoom& p) {
  ObjBuilder b;
  b.material("wall", {p.reflectance, p.reflectance, p.reflectance}, {p.radiance, p.radiance, p.radiance});
  const int n = p.res;
  // Floor and ceiling: unit squares [0,1]x[0,1], [1,2]x[0,1], [0,1]x[1,2] (x, z).
  const double sq[3][2] = {{0, 0}, {1, 0}, {0, 1}};
  int k = 0;
  auto group = [&](const std::string& name) {
    if (p.many_meshes || k == 0) b.group(p.many_meshes ? name : "room", "wall");
    ++k;
  };
  for (int i = 0; i < 3; ++i) {
    double x = sq[i][0], z = sq[i][1];
    group("floor" + std::to_string(i));
    b.quad_facing({x, 0, z}, {x + 1, 0, z}, {x + 1, 0, z + 1}, {x, 0, z + 1}, n, n, {x + 0.5, 1, z + 0.5});
    group("ceiling" + std::to_string(i));
    b.quad_facing({x, 1, z}, {x + 1, 1, z}, {x + 1, 1, z + 1}, {x, 1, z + 1}, n, n, {x + 0.5, 0, z + 0.5});
  }
  // Walls along the boundary, counter-clockwise seen from above (+y): interior on the left.
  const double poly[6][2] = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  for (int i = 0; i < 6; ++i) {
    const double* a = poly[i];
    const double* c = poly[(i + 1) % 6];
    double dx = c[0] - a[0], dz = c[1] - a[1], len = std::sqrt(dx * dx + dz * dz);
    // Left of (dx, dz) in the x-z plane seen from +y is (dz, -dx)... choose by the L's interior.
    P3 mid{0.5 * (a[0] + c[0]), 0.5, 0.5 * (a[1] + c[1])};
    P3 in1{mid[0] - dz / len * 0.1, 0.5, mid[2] + dx / len * 0.1};
    P3 in2{mid[0] + dz / len * 0.1, 0.5, mid[2] - dx / len * 0.1};
    auto inside = [](P3 q) {
      return (q[0] > 0 && q[0] < 2 && q[2] > 0 && q[2] < 1) || (q[0] > 0 && q[0] < 1 && q[2] > 0 && q[2] < 2);
    };
    P3 toward = inside(in1) ? in1 : in2;
    group("wall" + std::to_string(i));
    int m = std::max(1, int(std::lround(len * n)));
    b.quad_facing({a[0], 0, a[1]}, {c[0], 0, c[1]}, {c[0], 1, c[1]}, {a[0], 1, a[1]}, m, n, toward);
  }
  b.write(obj_path);
}

void write_sphere_furnace(const std::string& obj_path, const SphereFurnace& p) {
  ObjBuilder b;
  b.material("wall", {p.reflectance, p.reflectance, p.reflectance}, {p.radiance, p.radiance, p.radiance});
  b.group("sphere", "wall");
  // Shared vertices with exact inward normals: poles, then rings 1 .. rings-1.
  std::vector<P3> pos{{0, 1, 0}, {0, -1, 0}};
  for (int i = 1; i < p.rings; ++i)
    for (int j = 0; j < p.segments; ++j) {
      double th = M_PI * i / p.rings, ph = 2 * M_PI * j / p.segments;
      pos.push_back({std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)});
    }
  auto ring = [&](int i, int j) { return 2 + (i - 1) * p.segments + (j % p.segments); };
  std::vector<std::array<int, 3>> tris;
  // Inward-facing: counter-clockwise seen from the centre.
  for (int j = 0; j < p.segments; ++j) {
    tris.push_back({0, ring(1, j), ring(1, j + 1)});
    tris.push_back({1, ring(p.rings - 1, j + 1), ring(p.rings - 1, j)});
    for (int i = 1; i + 1 < p.rings; ++i) {
      tris.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      tris.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  }
  std::vector<P3> nrm;
  for (const P3& q : pos) nrm.push_back(mul(q, -1.0));
  b.mesh(pos, nrm, tris, {0, 0, 0});
  b.write(obj_path);
}

void write_small_squares(const std::string& obj_path, const SmallSquares& p) {
  ObjBuilder b;
  b.material("black", {0, 0, 0});
  b.material("light", {0, 0, 0}, {p.radiance, p.radiance, p.radiance});
  const double h = p.square / 2, o = (p.n - 1) * p.spacing / 2;
  for (int i = 0; i < p.n; ++i)
    for (int j = 0; j < p.n; ++j) {
      double x = i * p.spacing - o, z = j * p.spacing - o;
      b.group("square_" + std::to_string(i) + "_" + std::to_string(j), "black");
      b.quad_facing({x - h, 0, z - h}, {x + h, 0, z - h}, {x + h, 0, z + h}, {x - h, 0, z + h}, 1, 1, {x, 1, z});
    }
  b.group("light", "light");
  b.quad_facing({-0.5, 1, -0.5}, {0.5, 1, -0.5}, {0.5, 1, 0.5}, {-0.5, 1, 0.5}, 1, 1, {0, 0, 0});
  b.write(obj_path);
}

void write_low_occluder(const std::string& obj_path, const LowOccluder& p) {
  ObjBuilder b;
  b.material("black", {0, 0, 0});
  b.material("light", {0, 0, 0}, {p.radiance, p.radiance, p.radiance});
  const double F = p.floor / 2, a = p.light / 2, o = p.occluder / 2;
  b.group("floor", "black");
  b.quad_facing({-F, 0, -F}, {F, 0, -F}, {F, 0, F}, {-F, 0, F}, p.res, p.res, {0, 1, 0});
  b.group("occluder", "black");
  b.quad_facing({-o, p.gap, -o}, {o, p.gap, -o}, {o, p.gap, o}, {-o, p.gap, o}, 4, 4, {0, 1, 0});
  b.group("light", "light");
  b.quad_facing({-a, p.height, -a}, {a, p.height, -a}, {a, p.height, a}, {-a, p.height, a}, 1, 1, {0, 0, 0});
  b.write(obj_path);
}

void write_square_over_floor(const std::string& obj_path, const SquareOverFloor& p) {
  ObjBuilder b;
  b.material("black", {0, 0, 0});
  b.material("square", {0, 0, 0});
  const double F = p.floor_size / 2, a = p.square / 2, h = p.height;
  b.group("floor", "black");
  b.quad_facing({-F, 0, -F}, {F, 0, -F}, {F, 0, F}, {-F, 0, F}, p.res, p.res, {0, 1, 0});
  b.group("square", "square");
  b.quad_facing({-a, h, -a}, {a, h, -a}, {a, h, a}, {-a, h, a}, 1, 1, {0, 0, 0});
  b.write(obj_path);
}

void write_pane_under_light(const std::string& obj_path, const PaneUnderLight& p) {
  ObjBuilder b;
  b.material("black", {0, 0, 0});
  b.material("light", {0, 0, 0}, {p.radiance, p.radiance, p.radiance});
  b.material("glass", {0, 0, 0});
  for (size_t at = 0; at <= p.pane_mtl.size();) {
    size_t e = p.pane_mtl.find('\n', at);
    if (e == std::string::npos) e = p.pane_mtl.size();
    if (e > at) b.material_line(p.pane_mtl.substr(at, e - at));
    at = e + 1;
  }
  const double F = p.floor_size / 2, a = p.light_size / 2, g = p.pane / 2;
  b.group("floor", "black");
  b.quad_facing({-F, 0, -F}, {F, 0, -F}, {F, 0, F}, {-F, 0, F}, p.res, p.res, {0, 1, 0});
  b.group("pane", "glass");
  b.quad_facing({-g, p.pane_height, -g}, {g, p.pane_height, -g}, {g, p.pane_height, g}, {-g, p.pane_height, g},
                p.pane_res, p.pane_res, {0, p.light_height, 0}, !p.pane_faces_light);
  b.group("light", "light");
  b.quad_facing({-a, p.light_height, -a}, {a, p.light_height, -a}, {a, p.light_height, a}, {-a, p.light_height, a}, 1,
                1, {0, 0, 0});
  b.write(obj_path);
}

double disc_average_lambert(const std::vector<P3>& polygon, P3 x, double r, double L) {
  // Gauss-Legendre, 8 nodes on [0, 1] for the radius (weight r), 32 angles.
  const double gx[8] = {0.0198550717512319, 0.1016667612931866, 0.2372337950418355, 0.4082826787521751,
                        0.5917173212478249, 0.7627662049581645, 0.8983332387068134, 0.9801449282487681};
  const double gw[8] = {0.0506142681451881, 0.1111905172266872, 0.1568533229389436, 0.1813418916891810,
                        0.1813418916891810, 0.1568533229389436, 0.1111905172266872, 0.0506142681451881};
  double sum = 0;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 32; ++j) {
      double rho = gx[i] * r, a = 2 * M_PI * (j + 0.5) / 32;
      P3 q{x[0] + rho * std::cos(a), x[1], x[2] + rho * std::sin(a)};
      sum += gw[i] * r * rho * (2 * M_PI / 32) * lambert_irradiance(polygon, q, {0, 1, 0}, L);
    }
  return sum / (M_PI * r * r);
}

double low_occluder_irradiance(const LowOccluder& p, double x, double z) {
  auto rect = [&](double x0, double x1, double z0, double z1) {
    if (!(x1 > x0 && z1 > z0)) return 0.0;
    return lambert_irradiance({{x0, p.height, z0}, {x0, p.height, z1}, {x1, p.height, z1}, {x1, p.height, z0}},
                              {x, 0, z}, {0, 1, 0}, p.radiance);
  };
  const double a = p.light / 2, o = p.occluder / 2, s = p.height / p.gap;  // central projection from x
  // The occluder seen from (x, 0, z), projected onto the light's plane, is a square scaled by s.
  double px0 = x + (-o - x) * s, px1 = x + (o - x) * s, pz0 = z + (-o - z) * s, pz1 = z + (o - z) * s;
  double full = rect(-a, a, -a, a);
  double hidden = rect(std::max(-a, px0), std::min(a, px1), std::max(-a, pz0), std::min(a, pz1));
  return std::max(0.0, full - hidden);
}

void write_big_room(const std::string& obj_path, const BigRoom& p) {
  ObjBuilder b;
  b.material("white", {0.7, 0.7, 0.7});
  b.material("red", {0.6, 0.1, 0.1});
  b.material("blue", {0.1, 0.2, 0.6});
  b.material("light", {0.5, 0.5, 0.5}, {40, 38, 34});
  const double W = 10, H = 8;
  const P3 in{0, 4, 0};
  auto wall = [&](const char* name, const char* mat, P3 a, P3 c, P3 d, P3 e, int nu, int nv) {
    b.group(name, mat);
    b.quad_facing(a, c, d, e, nu, nv, in);
  };
  wall("floor", "white", {-W, 0, -W}, {W, 0, -W}, {W, 0, W}, {-W, 0, W}, 50, 50);
  wall("ceiling", "white", {-W, H, -W}, {W, H, -W}, {W, H, W}, {-W, H, W}, 40, 40);
  wall("wall_n", "red", {-W, 0, W}, {W, 0, W}, {W, H, W}, {-W, H, W}, 40, 16);
  wall("wall_s", "white", {-W, 0, -W}, {W, 0, -W}, {W, H, -W}, {-W, H, -W}, 40, 16);
  wall("wall_e", "blue", {W, 0, -W}, {W, 0, W}, {W, H, W}, {W, H, -W}, 40, 16);
  wall("wall_w", "white", {-W, 0, -W}, {-W, 0, W}, {-W, H, W}, {-W, H, -W}, 40, 16);
  for (int i = 0; i < 4; ++i) {
    double x = (i & 1) ? 4 : -4, z = (i & 2) ? 4 : -4;
    b.group("panel" + std::to_string(i), "light");
    b.quad_facing({x - 1, H - 0.01, z - 1}, {x + 1, H - 0.01, z - 1}, {x + 1, H - 0.01, z + 1},
                  {x - 1, H - 0.01, z + 1}, 2, 2, {x, 0, z});
  }
  uint64_t state = p.seed;
  auto U = [&]() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) * 0x1.0p-53;
  };
  const char* mats[3] = {"white", "red", "blue"};
  for (int k = 0; k < p.boxes; ++k) {
    double s = 0.05 * std::pow(60.0, U());                                                         // 0.05 .. 3
    double x = (U() * 2 - 1) * (W - 2), z = (U() * 2 - 1) * (W - 2), y = U() < 0.3 ? U() * 5 : 0;  // some float
    double h = s * (0.5 + U());
    int n = std::max(1, int(std::lround(1.5 * std::sqrt(s / 0.05))));  // finer grids on bigger boxes
    n = std::min(n, 6);
    b.group("box" + std::to_string(k), mats[k % 3]);
    P3 c{x, y + h / 2, z};
    P3 v[8] = {{x - s / 2, y, z - s / 2},     {x + s / 2, y, z - s / 2},    {x + s / 2, y + h, z - s / 2},
               {x - s / 2, y + h, z - s / 2}, {x - s / 2, y, z + s / 2},    {x + s / 2, y, z + s / 2},
               {x + s / 2, y + h, z + s / 2}, {x - s / 2, y + h, z + s / 2}};
    const int f[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {3, 2, 6, 7}, {0, 3, 7, 4}, {1, 2, 6, 5}};
    for (auto& q : f) b.quad_facing(v[q[0]], v[q[1]], v[q[2]], v[q[3]], n, n, c, true);
  }
  b.write(obj_path);
}

namespace {

// A closed box [lo, hi], faces outward, one quad each.
void add_box(ObjBuilder& b, P3 lo, P3 hi) {
  const P3 c = mul(add(lo, hi), 0.5);
  const P3 v[8] = {{lo[0], lo[1], lo[2]}, {hi[0], lo[1], lo[2]}, {hi[0], hi[1], lo[2]}, {lo[0], hi[1], lo[2]},
                   {lo[0], lo[1], hi[2]}, {hi[0], lo[1], hi[2]}, {hi[0], hi[1], hi[2]}, {lo[0], hi[1], hi[2]}};
  const int f[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {3, 2, 6, 7}, {0, 3, 7, 4}, {1, 2, 6, 5}};
  for (auto& q : f) b.quad_facing(v[q[0]], v[q[1]], v[q[2]], v[q[3]], 1, 1, c, true);
}

// A closed vertical cylinder standing on (x, y0, z), faces outward: its bottom cap lies in the
// plane y = y0 facing down.
void add_leg(ObjBuilder& b, double x, double y0, double z, double r, double h, int segments) {
  auto rim = [&](int k, double y) {
    const double a = 2 * M_PI * double(k % segments) / segments;
    return P3{x + r * std::cos(a), y, z + r * std::sin(a)};
  };
  for (int k = 0; k < segments; ++k) {
    b.quad_facing(rim(k, y0), rim(k + 1, y0), rim(k + 1, y0 + h), rim(k, y0 + h), 1, 1, {x, y0 + h / 2, z}, true);
    b.triangle_facing({x, y0, z}, rim(k, y0), rim(k + 1, y0), {x, y0 - 1, z});
    b.triangle_facing({x, y0 + h, z}, rim(k, y0 + h), rim(k + 1, y0 + h), {x, y0 + h + 1, z});
  }
}

}  // namespace

void write_furnished_room(const std::string& obj_path, const FurnishedRoom& p) {
  ObjBuilder b;
  b.comment("tpde-camera eye 0 170 -480 target 0 40 0 up 0 1 0 fov 65");
  b.material("floor", {0.35, 0.32, 0.28});
  b.material("wall", {0.75, 0.74, 0.7});
  b.material("ceiling", {0.8, 0.8, 0.8});
  b.material("wood", {0.45, 0.3, 0.18});
  b.material("fabric", {0.12, 0.16, 0.3});
  b.material("lamp", {0.8, 0.8, 0.8}, {12, 11.5, 10.5});
  // The room grows along x with the tables, so that they and their chairs never overlap (at
  // least 240 apart: a table's 200 and room for the chairs at its ends).
  const int n = std::max(1, p.tables), seg = std::max(3, p.segments);
  const double W = std::max(700.0, (240.0 * n + 200) / 2), D = 500, H = 300;
  const P3 in{0, 150, 0};
  auto surface = [&](const char* name, const char* mat, P3 a, P3 c, P3 d, P3 e) {
    b.group(name, mat);
    b.quad_facing(a, c, d, e, 1, 1, in);
  };
  surface("floor", "floor", {-W, 0, -D}, {W, 0, -D}, {W, 0, D}, {-W, 0, D});
  surface("ceiling", "ceiling", {-W, H, -D}, {W, H, -D}, {W, H, D}, {-W, H, D});
  surface("wall_north", "wall", {-W, 0, D}, {W, 0, D}, {W, H, D}, {-W, H, D});
  surface("wall_south", "wall", {-W, 0, -D}, {W, 0, -D}, {W, H, -D}, {-W, H, -D});
  surface("wall_east", "wall", {W, 0, -D}, {W, 0, D}, {W, H, D}, {W, H, -D});
  surface("wall_west", "wall", {-W, 0, -D}, {-W, 0, D}, {-W, H, D}, {-W, H, -D});
  for (int i = 0; i < 2; ++i) {
    const double x = i == 0 ? -300 : 300, y = H - 1;
    b.group("lamp" + std::to_string(i), "lamp");
    b.quad_facing({x - 150, y, -150}, {x + 150, y, -150}, {x + 150, y, 150}, {x - 150, y, 150}, 1, 1, {x, 0, 0});
  }
  // Tables in a row along x, each 200 x 90 with its chairs along both long sides.
  const double pitch = std::min(320.0, (2 * W - 200) / n);
  for (int t = 0; t < n; ++t) {
    const double cx = (t - (n - 1) / 2.0) * pitch;
    b.group("table" + std::to_string(t), "wood");
    add_box(b, {cx - 100, 72, -45}, {cx + 100, 76, 45});
    for (int k = 0; k < 4; ++k) add_leg(b, cx + ((k & 1) ? 92 : -92), 0, (k & 2) ? 38 : -38, 3, 72, seg);
    const int m = std::max(1, p.chairs_per_side);
    for (int side = 0; side < 2; ++side)
      for (int c = 0; c < m; ++c) {
        const double x = cx - 100 + 200 * (c + 0.5) / m, s = side == 0 ? -1 : 1, z = s * 70;
        b.group("chair" + std::to_string(t) + "_" + std::to_string(side) + "_" + std::to_string(c), "fabric");
        add_box(b, {x - 22, 44, z - 22}, {x + 22, 48, z + 22});
        add_box(b, {x - 22, 48, z + s * 20 - 2}, {x + 22, 95, z + s * 20 + 2});
        for (int k = 0; k < 4; ++k) add_leg(b, x + ((k & 1) ? 19 : -19), 0, z + ((k & 2) ? 19 : -19), 1.5, 44, seg);
      }
  }
  b.group("cabinet", "wood");
  add_box(b, {-250, 0, D - 50}, {250, 110, D});  // against the north wall, on the floor
  b.write(obj_path);
}

double lambert_irradiance(const std::vector<P3>& polygon, P3 x, P3 n, double L) {
  // Clip the polygon to the half-space above the tangent plane (Sutherland-Hodgman on one plane).
  std::vector<P3> q;
  const size_t m = polygon.size();
  for (size_t i = 0; i < m; ++i) {
    P3 a = polygon[i], b = polygon[(i + 1) % m];
    double da = dot(sub(a, x), n), db = dot(sub(b, x), n);
    if (da > 0) q.push_back(a);
    if ((da > 0) != (db > 0)) q.push_back(add(a, mul(sub(b, a), da / (da - db))));
  }
  if (q.size() < 3) return 0;
  double sum = 0;
  for (size_t i = 0; i < q.size(); ++i) {
    P3 a = unit(sub(q[i], x)), b = unit(sub(q[(i + 1) % q.size()], x));
    double theta = std::acos(std::max(-1.0, std::min(1.0, dot(a, b))));
    P3 g = cross(a, b);
    double gl = std::sqrt(dot(g, g));
    if (gl > 0) sum += theta * dot(mul(g, 1.0 / gl), n);
  }
  return 0.5 * L * std::fabs(sum);
}

double lambert_floor_disc_average(const std::vector<P3>& polygon, P3 x, double r, double L) {
  // Gauss-Legendre, 8 nodes on [0, 1] for the radius (weight r), 32 angles.
  const double gx[8] = {0.0198550717512319, 0.1016667612931866, 0.2372337950418355, 0.4082826787521751,
                        0.5917173212478249, 0.7627662049581645, 0.8983332387068134, 0.9801449282487681};
  const double gw[8] = {0.0506142681451881, 0.1111905172266872, 0.1568533229389436, 0.1813418916891810,
                        0.1813418916891810, 0.1568533229389436, 0.1111905172266872, 0.0506142681451881};
  double sum = 0;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 32; ++j) {
      const double rho = gx[i] * r, a = 2 * M_PI * (j + 0.5) / 32;
      const P3 p{x[0] + rho * std::cos(a), 0, x[2] + rho * std::sin(a)};
      sum += gw[i] * r * rho * (2 * M_PI / 32) * lambert_irradiance(polygon, p, {0, 1, 0}, L);
    }
  return sum / (M_PI * r * r);
}

}  // namespace tpde
