// OBJ/MTL loading as a sequence of named stages. Each input is read once (text_file.h); a light
// pre-scan of the OBJ text finds what tinyobjloader would accept silently but we must not
// (non-finite or unparsable coordinates, face indices out of range) so that the message can name
// the line, and keeps the coordinates in double precision; tinyobjloader then parses the same
// text (CRLF, negative indices, polygons, materials), and the result becomes a Scene.
#include <tiny_obj_loader.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string_view>

#include <tpde/load.h>

#include "scene/text_file.h"
#include "scene/texture.h"

namespace tpde {
namespace {

namespace fs = std::filesystem;

// ---- tokens and numbers ---------------------------------------------------------------------

// The whitespace-separated tokens of one line.
void split_tokens(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\f' || line[i] == '\v')) ++i;
    const size_t b = i;
    while (i < line.size() && !(line[i] == ' ' || line[i] == '\t' || line[i] == '\f' || line[i] == '\v')) ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
}

// Calls f(line_number, line) for every line of an LF-separated text.
template <class F>
void for_each_line(const std::string& text, F&& f) {
  long lineno = 0;
  size_t at = 0;
  while (at < text.size()) {
    size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    f(++lineno, std::string_view(text).substr(at, end - at));
    at = end + 1;
  }
}

bool parse_double(std::string_view s, double* out) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool parse_long(std::string_view s, long* out) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// ---- stage 1: pre-scan of the OBJ text ------------------------------------------------------

struct ObjPrescan {
  std::vector<double> xyz;                // `v` coordinates in double precision
  std::optional<Camera> camera;           // a `# tpde-camera` comment
};

// Checks one index of a face corner against the count of elements declared so far.
void check_index(const std::string& path, long line, std::string_view tok, long count, const char* what) {
  long idx = 0;
  if (!parse_long(tok, &idx))
    throw InputError(path, line, std::string("bad ") + what + " index '" + std::string(tok) + "'");
  if (idx == 0 || idx > count || idx < -count)
    throw InputError(path, line, std::string(what) + " index " + std::to_string(idx) + " out of range (" +
                                     std::to_string(count) + " defined so far)");
}

// "# tpde-camera eye X Y Z target X Y Z up X Y Z fov F", as tpde-scene writes for the Cornell box.
std::optional<Camera> parse_camera_comment(std::string_view line) {
  std::istringstream l{std::string(line.substr(std::string_view("# tpde-camera ").size()))};
  std::string k1, k2, k3, k4;
  Camera c;
  if (l >> k1 >> c.eye.x >> c.eye.y >> c.eye.z >> k2 >> c.target.x >> c.target.y >> c.target.z >> k3 >> c.up.x >>
          c.up.y >> c.up.z >> k4 >> c.fov_degrees &&
      k1 == "eye" && k2 == "target" && k3 == "up" && k4 == "fov")
    return c;
  return std::nullopt;
}

ObjPrescan prescan_obj(const std::string& path, const std::string& text) {
  ObjPrescan pre;
  long nv = 0, nvt = 0, nvn = 0;
  std::vector<std::string_view> t;
  for_each_line(text, [&](long lineno, std::string_view line) {
    if (line.rfind("# tpde-camera ", 0) == 0 && !pre.camera) pre.camera = parse_camera_comment(line);
    split_tokens(line, t);
    if (t.empty() || t[0][0] == '#') return;
    const std::string_view k = t[0];
    if (k == "v" || k == "vn" || k == "vt") {
      const size_t need = k == "vt" ? 1 : 3;
      if (t.size() < need + 1)
        throw InputError(path, lineno, "'" + std::string(k) + "' needs " + std::to_string(need) + " numbers");
      for (size_t i = 1; i <= need; ++i) {
        double x;
        if (!parse_double(t[i], &x) || !std::isfinite(x))
          throw InputError(path, lineno, "'" + std::string(k) + "' has a non-finite or unreadable number '" +
                                             std::string(t[i]) + "'");
        if (k == "v") pre.xyz.push_back(x);
      }
      (k == "v" ? nv : k == "vt" ? nvt : nvn)++;
    } else if (k == "f") {
      if (t.size() < 4) throw InputError(path, lineno, "a face needs at least 3 vertices");
      for (size_t i = 1; i < t.size(); ++i) {
        std::string_view parts[3];
        int p = 0;
        size_t b = 0;
        const std::string_view c = t[i];
        for (size_t j = 0; j <= c.size(); ++j) {
          if (j < c.size() && c[j] != '/') continue;
          if (p > 2) throw InputError(path, lineno, "bad face corner '" + std::string(c) + "'");
          parts[p++] = c.substr(b, j - b);
          b = j + 1;
        }
        check_index(path, lineno, parts[0], nv, "vertex");
        if (!parts[1].empty()) check_index(path, lineno, parts[1], nvt, "texture coordinate");
        if (!parts[2].empty()) check_index(path, lineno, parts[2], nvn, "normal");
      }
    }
  });
  return pre;
}

// ---- stage 2: tinyobjloader over the same text ----------------------------------------------

// Reads each MTL file the OBJ names once (relative to the OBJ's folder), for tinyobjloader, and
// remembers where each material is defined so that messages can name its line.
class MtlReader final : public tinyobj::MaterialReader {
 public:
  explicit MtlReader(fs::path dir) : dir_(std::move(dir)) {}
  bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* index, std::string* warn, std::string* err) override {
    const std::string file = (dir_ / name).string();
    std::error_code ec;
    if (!fs::exists(file, ec) || fs::is_directory(file, ec)) {
      if (warn) *warn += "material file '" + name + "' not found\n";
      return false;
    }
    const std::string text = read_text_file(file);
    for_each_line(text, [&](long lineno, std::string_view line) {
      std::vector<std::string_view> t;
      split_tokens(line, t);
      if (t.size() >= 2 && t[0] == "newmtl") defined_at.emplace(std::string(t[1]), std::make_pair(file, lineno));
    });
    std::istringstream in(text);
    tinyobj::LoadMtl(index, materials, &in, warn, err);
    return true;
  }
  std::map<std::string, std::pair<std::string, long>> defined_at;  // material -> (MTL file, line)

 private:
  fs::path dir_;
};

struct ParsedObj {
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
};

ParsedObj parse_obj(const std::string& path, const std::string& text, MtlReader& mtl,
                    std::vector<std::string>& warnings) {
  ParsedObj p;
  std::string warn, err;
  std::istringstream in(text);
  // Polygons are fanned in build_meshes, from their indices alone: tinyobjloader's triangulation
  // looks at float coordinates and could split a quad differently once the scene is moved or scaled.
  const bool ok = tinyobj::LoadObj(&p.attrib, &p.shapes, &p.materials, &warn, &err, &in, &mtl,
                                   /*triangulate=*/false, /*default_vcols_fallback=*/false);
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    std::replace(err.begin(), err.end(), '\n', ' ');
    throw InputError(path, 0, err.empty() ? "cannot parse" : err);
  }
  std::istringstream w(warn);
  std::string l;
  while (std::getline(w, l))
    if (!l.empty()) warnings.push_back(path + ": " + l);
  return p;
}

// ---- stage 3: materials ---------------------------------------------------------------------

bool nonzero3(const tinyobj::real_t* v) { return v[0] != 0 || v[1] != 0 || v[2] != 0; }

// The illumination models under which Tf filters the light passing through (MTL specification).
bool transparent_illum(int illum) { return illum == 4 || illum == 6 || illum == 7 || illum == 9; }

// The map_Kd textures of the materials, each file read once; a texture that cannot be found or
// decoded is one warning naming it, and its materials keep Kd.
class TextureTable {
 public:
  TextureTable(Scene& s, std::vector<std::string>& warnings) : s_(s), warnings_(warnings) {}
  int32_t get(const std::string& mtl_file, const std::string& name) {
    const std::string key = mtl_file + "\n" + name;
    if (auto it = by_name_.find(key); it != by_name_.end()) return it->second;
    int32_t id = -1;
    const std::string file = resolve_texture_path(fs::path(mtl_file).parent_path(), name);
    if (file.empty()) {
      warnings_.push_back(mtl_file + ": texture '" + name + "' not found: its materials use Kd");
    } else if (auto it = by_file_.find(file); it != by_file_.end()) {
      id = it->second;
    } else {
      try {
        s_.textures.push_back(load_texture(file));
        id = int32_t(s_.textures.size() - 1);
        by_file_.emplace(file, id);
      } catch (const std::exception& e) {
        warnings_.push_back(file + ": texture " + e.what() + ": its materials use Kd");
      }
    }
    by_name_.emplace(key, id);
    return id;
  }

 private:
  Scene& s_;
  std::vector<std::string>& warnings_;
  std::map<std::string, int32_t> by_name_, by_file_;
};

// Kd must be a reflectance, Ke a non-negative radiance, d and Tf fractions. Thin transparency:
// a fraction 1 - d passes (dissolve), and of the rest, Tf passes where illum says transparent;
// what does not pass reflects by Kd (or map_Kd, which replaces Kd). Terms a diffuse solver does
// not use are named once in a warning.
void convert_materials(const std::string& path, const ParsedObj& p, const MtlReader& mtl, Scene& s,
                       std::vector<std::string>& warnings) {
  std::set<std::string> ignored;
  TextureTable textures(s, warnings);
  for (const tinyobj::material_t& m : p.materials) {
    Material mat;
    mat.name = m.name;
    const auto it = mtl.defined_at.find(m.name);
    const auto where = it != mtl.defined_at.end() ? it->second : std::make_pair(path, 0L);
    auto bad = [&](const std::string& what) { return InputError(where.first, where.second, "material '" + m.name + "': " + what); };
    if (!(m.dissolve >= 0 && m.dissolve <= 1)) throw bad("d must lie in [0, 1] (1 is opaque)");
    const bool filter = transparent_illum(m.illum);
    for (int c = 0; c < 3; ++c) {
      mat.kd[c] = static_cast<float>(m.diffuse[c]);
      mat.ke[c] = static_cast<float>(m.emission[c]);
      if (!(m.diffuse[c] >= 0 && m.diffuse[c] <= 1)) throw bad("Kd must lie in [0, 1] (it is a reflectance)");
      if (!(m.emission[c] >= 0) || !std::isfinite(m.emission[c])) throw bad("Ke must be finite and >= 0");
      if (filter && !(m.transmittance[c] >= 0 && m.transmittance[c] <= 1))
        throw bad("Tf must lie in [0, 1] (it is the fraction passing through)");
      const double tf = filter ? m.transmittance[c] : 0.0;
      mat.transmit[c] = static_cast<float>((1.0 - m.dissolve) + m.dissolve * tf);
    }
    if (!m.diffuse_texname.empty()) mat.kd_map = textures.get(where.first, m.diffuse_texname);
    if (nonzero3(m.specular)) ignored.insert("Ks");
    if (m.roughness != 0 || m.metallic != 0 || m.sheen != 0) ignored.insert("PBR terms");
    const std::pair<const std::string*, const char*> maps[] = {
        {&m.ambient_texname, "map_Ka"},  {&m.specular_texname, "map_Ks"}, {&m.specular_highlight_texname, "map_Ns"},
        {&m.bump_texname, "map_bump"},   {&m.displacement_texname, "disp"}, {&m.alpha_texname, "map_d"},
        {&m.reflection_texname, "refl"}, {&m.emissive_texname, "map_Ke"}, {&m.normal_texname, "norm"},
        {&m.roughness_texname, "map_Pr"}, {&m.metallic_texname, "map_Pm"}};
    for (const auto& [tex, key] : maps)
      if (!tex->empty()) ignored.insert(key);
    s.materials.push_back(mat);
  }
  if (!ignored.empty()) {
    std::string names;
    for (const std::string& n : ignored) names += (names.empty() ? "" : ", ") + n;
    warnings.push_back(path + ": ignoring MTL terms a diffuse solver does not use: " + names);
  }
}

// ---- stage 4: positions, recentred in double precision ---------------------------------------

void recentre_positions(const std::string& path, const std::vector<double>& xyz, const ParsedObj& p, Scene& s) {
  const auto& a = p.attrib;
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
    double q[3];
    for (int c = 0; c < 3; ++c) q[c] = xyz[3 * i + c] - s.offset[c];
    s.positions[i] = float3{float(q[0]), float(q[1]), float(q[2])};
    r2 = std::max(r2, q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
  }
  s.radius = float(std::sqrt(r2));
  s.normals.resize(a.normals.size() / 3);
  for (size_t i = 0; i < s.normals.size(); ++i)
    s.normals[i] = float3{float(a.normals[3 * i]), float(a.normals[3 * i + 1]), float(a.normals[3 * i + 2])};
  s.texcoords.resize(a.texcoords.size() / 2);
  for (size_t i = 0; i < s.texcoords.size(); ++i)
    s.texcoords[i] = float2{float(a.texcoords[2 * i]), float(a.texcoords[2 * i + 1])};
}

// ---- stage 5: meshes ------------------------------------------------------------------------

// One mesh per OBJ object/group (tinyobjloader's shape) and material: files such as the McGuire
// Cornell box mark objects by `usemtl` and put `g` after the faces it names. Each polygon is
// fanned (v0, vk, vk+1) with its material.
void build_meshes(const std::string& path, const ParsedObj& p, Scene& s, std::vector<std::string>& warnings) {
  const uint32_t default_mat = static_cast<uint32_t>(s.materials.size());
  const size_t nv = s.positions.size();
  bool used_default = false;
  for (const tinyobj::shape_t& sh : p.shapes) {
    std::vector<tinyobj::index_t> idx;
    std::vector<uint32_t> mat_of;
    size_t at = 0;
    for (size_t f = 0; f < sh.mesh.num_face_vertices.size(); ++f) {
      const size_t nv_f = sh.mesh.num_face_vertices[f];
      int mid = f < sh.mesh.material_ids.size() ? sh.mesh.material_ids[f] : -1;
      if (mid < 0 || mid >= int(default_mat)) mid = int(default_mat), used_default = true;
      for (size_t k = 1; k + 1 < nv_f; ++k) {
        idx.push_back(sh.mesh.indices[at]);
        idx.push_back(sh.mesh.indices[at + k]);
        idx.push_back(sh.mesh.indices[at + k + 1]);
        mat_of.push_back(uint32_t(mid));
      }
      at += nv_f;
    }
    std::vector<uint32_t> order;  // materials in order of first appearance
    for (uint32_t m : mat_of)
      if (std::find(order.begin(), order.end(), m) == order.end()) order.push_back(m);
    for (uint32_t mat : order) {
      Mesh mesh;
      mesh.name = sh.name.empty() ? "mesh" + std::to_string(s.meshes.size()) : sh.name;
      if (order.size() > 1) mesh.name += ":" + (mat < default_mat ? s.materials[mat].name : std::string("(default)"));
      mesh.first_tri = static_cast<uint32_t>(s.triangles.size());
      const uint32_t mesh_id = static_cast<uint32_t>(s.meshes.size());
      for (size_t f = 0; f < mat_of.size(); ++f) {
        if (mat_of[f] != mat) continue;
        Triangle t;
        for (int k = 0; k < 3; ++k) {
          const int vi = idx[3 * f + k].vertex_index, ni = idx[3 * f + k].normal_index;
          const int ti = idx[3 * f + k].texcoord_index;
          // The pre-scan checked every index; this guards against what the parser makes of
          // corners it half-understands (a fuzzed "2//" gave a normal index with no normals).
          if (vi < 0 || size_t(vi) >= nv) throw InputError(path, 0, "a face refers to a vertex that does not exist");
          t.v[k] = static_cast<uint32_t>(vi);
          t.n[k] = ni >= 0 && size_t(ni) < s.normals.size() ? ni : -1;
          t.t[k] = ti >= 0 && size_t(ti) < s.texcoords.size() ? ti : -1;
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
    warnings.push_back(path + ": faces without a material get a grey default (Kd 0.5)");
  }
}

// ---- stage 6: textured faces without texture coordinates ------------------------------------

// A face of a textured material without `vt` on every corner has no place in its texture: it
// gets a copy of its material with the texture's mean as Kd (one warning per material).
void untextured_faces(const std::string& path, Scene& s, std::vector<std::string>& warnings) {
  std::map<uint32_t, uint32_t> twin;
  for (Triangle& t : s.triangles) {
    const Material& m = s.materials[t.material];
    if (m.kd_map < 0 || (t.t[0] >= 0 && t.t[1] >= 0 && t.t[2] >= 0)) continue;
    auto it = twin.find(t.material);
    if (it == twin.end()) {
      Material c = m;
      c.name = m.name + " (no vt)";
      c.kd = s.textures[size_t(m.kd_map)].mean;
      c.kd_map = -1;
      warnings.push_back(path + ": faces of material '" + m.name +
                         "' have no texture coordinates: they use the mean of its texture");
      s.materials.push_back(c);
      it = twin.emplace(t.material, uint32_t(s.materials.size() - 1)).first;
    }
    t.material = it->second;
  }
}

void check_geometry(const std::string& path, const Scene& s) {
  if (s.triangles.empty()) throw InputError(path, 0, "no geometry: the file has no faces");
}

}  // namespace

LoadResult load_obj(const std::string& path) {
  LoadResult res;
  Scene& s = res.scene;
  s.path = path;
  const std::string text = read_text_file(path);
  const ObjPrescan pre = prescan_obj(path, text);
  MtlReader mtl(fs::path(path).parent_path());
  const ParsedObj parsed = parse_obj(path, text, mtl, res.warnings);
  convert_materials(path, parsed, mtl, s, res.warnings);
  recentre_positions(path, pre.xyz, parsed, s);
  build_meshes(path, parsed, s, res.warnings);
  untextured_faces(path, s, res.warnings);
  check_geometry(path, s);
  s.camera = pre.camera;
  return res;
}

}  // namespace tpde
