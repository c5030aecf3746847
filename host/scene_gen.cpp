// Scene generators and Lambert's polygon-irradiance formula.
#include "scene_gen.h"

#include <cmath>
#include <fstream>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "atomic_file.h"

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

void ObjBuilder::group(const std::string& name, const std::string& material) {
  body_.push_back("g " + name);
  body_.push_back("usemtl " + material);
}

void ObjBuilder::quad(P3 a, P3 b, P3 c, P3 d, int nu, int nv) {
  const size_t base = vertices_ + 1;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      double s = double(i) / nu, t = double(j) / nv;
      P3 p = add(add(mul(a, (1 - s) * (1 - t)), mul(b, s * (1 - t))), add(mul(c, s * t), mul(d, (1 - s) * t)));
      body_.push_back(fmt3("v", p));
      ++vertices_;
    }
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      size_t v00 = base + j * (nu + 1) + i, v10 = v00 + 1, v01 = v00 + nu + 1, v11 = v01 + 1;
      body_.push_back("f " + std::to_string(v00) + " " + std::to_string(v10) + " " + std::to_string(v11) + " " +
                      std::to_string(v01));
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
    o << "# written by tpde-scene\nmtllib " << mtl.filename().string() << "\n";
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
  wall("light", "light", {343, 548.0, 227}, {343, 548.0, 332}, {213, 548.0, 332}, {213, 548.0, 227},
       {278, 0, 279.6}, false);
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
  b.write(obj_path);
}

void write_light_over_floor(const std::string& obj_path, const LightOverFloor& p) {
  ObjBuilder b;
  b.material("black", {0, 0, 0});
  b.material("light", {0, 0, 0}, {p.radiance, p.radiance, p.radiance});
  const double F = p.floor_size / 2, a = p.light_size / 2, h = p.height;
  b.group("floor", "black");
  b.quad_facing({-F, 0, -F}, {F, 0, -F}, {F, 0, F}, {-F, 0, F}, p.res, p.res, {0, 1, 0});
  b.group("light", "light");
  b.quad_facing({-a, h, -a}, {a, h, -a}, {a, h, a}, {-a, h, a}, 1, 1, {0, 0, 0});
  b.write(obj_path);
}

void write_furnace_box(const std::string& obj_path, const FurnaceBox& p) {
  ObjBuilder b;
  const double L = p.radiance;
  b.material("wall", {p.reflectance, p.reflectance, p.reflectance}, {L, L, L});
  const double s = p.size / 2;
  const P3 o{0, 0, 0};
  // Six faces of the cube, each given by its four corners.
  const P3 c[8] = {{-s, -s, -s}, {s, -s, -s}, {s, s, -s}, {-s, s, -s}, {-s, -s, s}, {s, -s, s}, {s, s, s}, {-s, s, s}};
  const int f[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {3, 2, 6, 7}, {0, 3, 7, 4}, {1, 2, 6, 5}};
  const char* names[6] = {"back", "front", "bottom", "top", "left", "right"};
  if (!p.six_meshes) b.group("box", "wall");
  for (int k = 0; k < 6; ++k) {
    if (p.six_meshes) b.group(names[k], "wall");
    b.quad_facing(c[f[k][0]], c[f[k][1]], c[f[k][2]], c[f[k][3]], p.res, p.res, o);
  }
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

}  // namespace tpde
