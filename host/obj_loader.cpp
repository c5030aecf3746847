// OBJ/MTL loading. tinyobjloader does the parsing (CRLF, negative indices, polygons); a light
// line scan beforehand finds what it would accept silently but we must not (non-finite or
// unparsable coordinates, face indices out of range), so the message can name the line.
#include "obj_loader.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "errors.h"

namespace tpde {
namespace {

namespace fs = std::filesystem;

void check_readable(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path, 0, "no such file");
  if (fs::is_directory(path, ec)) throw InputError(path, 0, "is a directory, not an OBJ file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path, 0, "cannot be read");
}

// Splits a line into whitespace-separated tokens (CR counts as whitespace).
std::vector<std::string> tokens(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : line) {
    if (ch == ' ' || ch == '\t' || ch == '\r' || ch == '\f' || ch == '\v') {
      if (!cur.empty()) out.push_back(cur), cur.clear();
    } else {
      cur += ch;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

bool parse_finite(const std::string& s, double* out) {
  char* end = nullptr;
  double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0') return false;
  *out = v;
  return std::isfinite(v);
}

bool parse_int(const std::string& s, long* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  long v = std::strtol(s.c_str(), &end, 10);
  if (end == s.c_str() || *end != '\0') return false;
  *out = v;
  return true;
}

// Checks one index of a face corner against the count of elements declared so far.
void check_index(const std::string& path, long line, const std::string& tok, long count,
                 const char* what) {
  long idx = 0;
  if (!parse_int(tok, &idx)) throw InputError(path, line, std::string("bad ") + what + " index '" + tok + "'");
  if (idx == 0 || idx > count || idx < -count) {
    throw InputError(path, line, std::string(what) + " index " + std::to_string(idx) + " out of range (" +
                                     std::to_string(count) + " defined so far)");
  }
}

// Returns the `v` coordinates in double precision: tinyobjloader keeps floats, which would lose a
// scene placed far from the origin before it can be recentred.
std::vector<double> prescan_obj(const std::string& path) {
  std::vector<double> xyz;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  long lineno = 0, nv = 0, nvt = 0, nvn = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::vector<std::string> t = tokens(line);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string& k = t[0];
    if (k == "v" || k == "vn" || k == "vt") {
      size_t need = k == "vt" ? 1 : 3;
      if (t.size() < need + 1) throw InputError(path, lineno, "'" + k + "' needs " + std::to_string(need) + " numbers");
      for (size_t i = 1; i <= need; ++i) {
        double x;
        if (!parse_finite(t[i], &x))
          throw InputError(path, lineno, "'" + k + "' has a non-finite or unreadable number '" + t[i] + "'");
        if (k == "v") xyz.push_back(x);
      }
      (k == "v" ? nv : k == "vt" ? nvt : nvn)++;
    } else if (k == "f") {
      if (t.size() < 4) throw InputError(path, lineno, "a face needs at least 3 vertices");
      for (size_t i = 1; i < t.size(); ++i) {
        std::string parts[3];
        int p = 0;
        for (char ch : t[i]) {
          if (ch == '/') {
            if (++p > 2) throw InputError(path, lineno, "bad face corner '" + t[i] + "'");
          } else {
            parts[p] += ch;
          }
        }
        check_index(path, lineno, parts[0], nv, "vertex");
        if (!parts[1].empty()) check_index(path, lineno, parts[1], nvt, "texture coordinate");
        if (!parts[2].empty()) check_index(path, lineno, parts[2], nvn, "normal");
      }
    }
  }
  return xyz;
}

// Line of each `newmtl` in the MTL files the OBJ names, for messages about a material.
std::map<std::string, std::pair<std::string, long>> material_lines(const std::string& obj_path) {
  std::map<std::string, std::pair<std::string, long>> out;
  std::ifstream in(obj_path, std::ios::binary);
  std::string line;
  fs::path dir = fs::path(obj_path).parent_path();
  while (std::getline(in, line)) {
    std::vector<std::string> t = tokens(line);
    if (t.size() < 2 || t[0] != "mtllib") continue;
    for (size_t i = 1; i < t.size(); ++i) {
      std::string mtl = (dir / t[i]).string();
      std::ifstream m(mtl, std::ios::binary);
      std::string ml;
      long n = 0;
      while (std::getline(m, ml)) {
        ++n;
        std::vector<std::string> mt = tokens(ml);
        if (mt.size() >= 2 && mt[0] == "newmtl") out.emplace(mt[1], std::make_pair(mtl, n));
      }
    }
  }
  return out;
}

bool nonzero3(const tinyobj::real_t* v) { return v[0] != 0 || v[1] != 0 || v[2] != 0; }

// The `mtllib` files the OBJ names that do not exist, as "name (line N)".
std::vector<std::string> missing_mtllibs(const std::string& obj_path) {
  std::vector<std::string> out;
  std::ifstream in(obj_path, std::ios::binary);
  std::string line;
  long n = 0;
  fs::path dir = fs::path(obj_path).parent_path();
  while (std::getline(in, line)) {
    ++n;
    std::vector<std::string> t = tokens(line);
    if (t.size() < 2 || t[0] != "mtllib") continue;
    for (size_t i = 1; i < t.size(); ++i) {
      std::error_code ec;
      if (!fs::is_regular_file(dir / t[i], ec)) out.push_back("'" + t[i] + "' (line " + std::to_string(n) + ")");
    }
  }
  return out;
}

}  // namespace

LoadResult load_obj(const std::string& path) {
  check_readable(path);
  const std::vector<double> xyz = prescan_obj(path);

  tinyobj::ObjReaderConfig cfg;
  // Polygons are fanned here, from their indices alone: tinyobjloader's triangulation looks at
  // float coordinates and could split a quad differently once the scene is moved or scaled.
  cfg.triangulate = false;
  cfg.vertex_color = false;
  cfg.mtl_search_path = fs::path(path).parent_path().string();
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(path, cfg)) {
    std::string e = reader.Error();
    while (!e.empty() && (e.back() == '\n' || e.back() == '\r')) e.pop_back();
    for (char& c : e) if (c == '\n') c = ' ';
    throw InputError(path, 0, e.empty() ? "cannot parse" : e);
  }

  LoadResult res;
  Scene& s = res.scene;
  s.path = path;
  {
    std::istringstream w(reader.Warning());
    std::string l;
    while (std::getline(w, l))
      if (!l.empty()) res.warnings.push_back(path + ": " + l);
  }

  // Materials: Kd must be a reflectance, Ke a non-negative radiance.
  auto lines = material_lines(path);
  std::set<std::string> ignored;
  for (const tinyobj::material_t& m : reader.GetMaterials()) {
    Material mat;
    mat.name = m.name;
    auto where = lines.count(m.name) ? lines[m.name] : std::make_pair(path, 0L);
    for (int c = 0; c < 3; ++c) {
      mat.kd[c] = static_cast<float>(m.diffuse[c]);
      mat.ke[c] = static_cast<float>(m.emission[c]);
      if (!(m.diffuse[c] >= 0 && m.diffuse[c] <= 1))
        throw InputError(where.first, where.second,
                         "material '" + m.name + "': Kd must lie in [0, 1] (it is a reflectance)");
      if (!(m.emission[c] >= 0) || !std::isfinite(m.emission[c]))
        throw InputError(where.first, where.second, "material '" + m.name + "': Ke must be finite and >= 0");
    }
    if (nonzero3(m.specular)) ignored.insert("Ks");
    if (nonzero3(m.transmittance)) ignored.insert("Tf");
    if (m.dissolve < 1) ignored.insert("d");
    if (m.roughness != 0 || m.metallic != 0 || m.sheen != 0) ignored.insert("PBR terms");
    for (const std::string* tex : {&m.ambient_texname, &m.diffuse_texname, &m.specular_texname,
                                   &m.specular_highlight_texname, &m.bump_texname, &m.displacement_texname,
                                   &m.alpha_texname, &m.reflection_texname, &m.emissive_texname,
                                   &m.normal_texname, &m.roughness_texname, &m.metallic_texname})
      if (!tex->empty()) ignored.insert("texture maps");
    s.materials.push_back(mat);
  }
  if (!ignored.empty()) {
    std::string names;
    for (const std::string& n : ignored) names += (names.empty() ? "" : ", ") + n;
    res.warnings.push_back(path + ": ignoring MTL terms a diffuse solver does not use: " + names);
  }
  const uint32_t default_mat = static_cast<uint32_t>(s.materials.size());
  bool used_default = false;

  // Positions, recentred on the bounding-box centre in double precision.
  const auto& a = reader.GetAttrib();
  const size_t nv = a.vertices.size() / 3;
  if (xyz.size() != 3 * nv) throw InputError(path, 0, "vertex count disagrees with the OBJ parser");
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < nv; ++i)
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], xyz[3 * i + c]);
      hi[c] = std::max(hi[c], xyz[3 * i + c]);
    }
  for (int c = 0; c < 3; ++c) s.offset[c] = nv ? 0.5 * (lo[c] + hi[c]) : 0.0;
  s.positions.resize(nv);
  double r2 = 0;
  for (size_t i = 0; i < nv; ++i) {
    double p[3];
    for (int c = 0; c < 3; ++c) p[c] = xyz[3 * i + c] - s.offset[c];
    s.positions[i] = float3{float(p[0]), float(p[1]), float(p[2])};
    r2 = std::max(r2, p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
  }
  s.radius = float(std::sqrt(r2));
  s.normals.resize(a.normals.size() / 3);
  for (size_t i = 0; i < s.normals.size(); ++i)
    s.normals[i] = float3{float(a.normals[3 * i]), float(a.normals[3 * i + 1]), float(a.normals[3 * i + 2])};

  // One mesh per OBJ object/group (tinyobjloader's shape) and material: files such as the
  // McGuire Cornell box mark objects by `usemtl` and put `g` after the faces it names.
  for (const tinyobj::shape_t& sh : reader.GetShapes()) {
    // Fan each polygon (v0, vk, vk+1); one material per resulting triangle.
    std::vector<tinyobj::index_t> idx;
    std::vector<int> poly_mat;
    size_t at = 0;
    for (size_t f = 0; f < sh.mesh.num_face_vertices.size(); ++f) {
      const size_t nv_f = sh.mesh.num_face_vertices[f];
      for (size_t k = 1; k + 1 < nv_f; ++k) {
        idx.push_back(sh.mesh.indices[at]);
        idx.push_back(sh.mesh.indices[at + k]);
        idx.push_back(sh.mesh.indices[at + k + 1]);
        poly_mat.push_back(f < sh.mesh.material_ids.size() ? sh.mesh.material_ids[f] : -1);
      }
      at += nv_f;
    }
    const size_t nf = idx.size() / 3;
    std::vector<uint32_t> mat_of(nf);
    std::vector<uint32_t> order;  // materials in order of first appearance
    for (size_t f = 0; f < nf; ++f) {
      int mid = poly_mat[f];
      if (mid < 0 || mid >= int(default_mat)) mid = int(default_mat), used_default = true;
      mat_of[f] = uint32_t(mid);
      if (std::find(order.begin(), order.end(), mat_of[f]) == order.end()) order.push_back(mat_of[f]);
    }
    for (uint32_t mat : order) {
      Mesh mesh;
      mesh.name = sh.name.empty() ? "mesh" + std::to_string(s.meshes.size()) : sh.name;
      if (order.size() > 1)
        mesh.name += ":" + (mat < default_mat ? s.materials[mat].name : std::string("(default)"));
      mesh.first_tri = static_cast<uint32_t>(s.triangles.size());
      const uint32_t mesh_id = static_cast<uint32_t>(s.meshes.size());
      for (size_t f = 0; f < nf; ++f) {
        if (mat_of[f] != mat) continue;
        Triangle t;
        for (int k = 0; k < 3; ++k) {
          const int vi = idx[3 * f + k].vertex_index, ni = idx[3 * f + k].normal_index;
          // The pre-scan checked every index; this guards against what the parser makes of
          // corners it half-understands (a fuzzed "2//" gave a normal index with no normals).
          if (vi < 0 || size_t(vi) >= nv) throw InputError(path, 0, "a face refers to a vertex that does not exist");
          t.v[k] = static_cast<uint32_t>(vi);
          t.n[k] = ni >= 0 && size_t(ni) < s.normals.size() ? ni : -1;
        }
        t.material = mat;
        t.mesh = mesh_id;
        s.triangles.push_back(t);
      }
      mesh.tri_count = static_cast<uint32_t>(s.triangles.size()) - mesh.first_tri;
      s.meshes.push_back(mesh);
    }
  }
  if (used_default) {
    Material m;
    m.name = "(default)";
    m.kd = {0.5f, 0.5f, 0.5f};
    s.materials.push_back(m);
    res.warnings.push_back(path + ": faces without a material get a grey default (Kd 0.5)");
  }
  if (s.triangles.empty()) throw InputError(path, 0, "no geometry: the file has no faces");
  double emitted = 0;
  for (uint32_t i = 0; i < s.triangles.size(); ++i)
    if (s.materials[s.triangles[i].material].emits()) emitted += s.area(i);
  if (!(emitted > 0)) {
    std::string hint;
    for (const std::string& m : missing_mtllibs(path)) hint += (hint.empty() ? " (material file " : ", ") + m;
    if (!hint.empty()) hint += " not found)";
    throw InputError(path, 0, "no emitter: no face has a material with Ke > 0 and non-zero area" + hint);
  }
  return res;
}

}  // namespace tpde
