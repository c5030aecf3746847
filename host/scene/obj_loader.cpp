// OBJ/MTL loading as a sequence of named stages. Each input is read once (text_file.h); the OBJ
// parser (obj_parser.h) reads the OBJ text, refusing what would make the scene wrong with its line,
// and reads each MTL file its `mtllib` lines name through MtlReader (mtl_reader.h: a pre-scan, then
// tinyobjloader's LoadMtl); the result becomes a Scene holding the vertices its faces use, recentred.
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string_view>

#include <tpde/load.h>
#include <tpde/output.h>

#include "scene/mtl_reader.h"
#include "scene/obj_parser.h"
#include "scene/text_file.h"
#include "scene/texture.h"

namespace tpde {
namespace {

namespace fs = std::filesystem;

// (stage 1, the parse, is obj_parser.cpp)

std::string short_number(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

// ---- stage 2: the MTL files' warnings -------------------------------------------------------

// tinyobjloader's LoadMtl repeats "Both `d` and `Tr` parameters defined for ..." per material: once,
// with the count and the materials.
void mtl_warnings(const std::string& path, const MtlReader& mtl, std::vector<std::string>& warnings) {
  std::istringstream w(mtl.warnings);
  std::string l, both;
  int both_count = 0;
  while (std::getline(w, l)) {
    if (l.empty()) continue;
    const size_t q = l.find("Both `d` and `Tr` parameters defined for \"");
    if (q == std::string::npos) {
      warnings.push_back(path + ": " + l);
      continue;
    }
    const size_t b = q + 42, e = l.find('"', b);
    both += (both_count++ ? ", " : "") + l.substr(b, e == std::string::npos ? std::string::npos : e - b);
  }
  if (both_count)
    warnings.push_back(path + ": " + std::to_string(both_count) + " material" +
                       (both_count > 1 ? "s define" : " defines") + " both `d` and `Tr`; `d` is used (" + both + ")");
}

// ---- stage 3: materials ---------------------------------------------------------------------

bool nonzero3(const tinyobj::real_t* v) { return v[0] != 0 || v[1] != 0 || v[2] != 0; }

// The illumination models under which Tf filters the light passing through (MTL specification).
bool transparent_illum(int illum) { return illum == 4 || illum == 6 || illum == 7 || illum == 9; }

// The map_Kd textures of the materials, each file read once; a texture that cannot be found or
// decoded is one warning naming it, and its materials keep Kd. Every file found is an input, so
// that no output may replace it.
class TextureTable {
 public:
  TextureTable(Scene& s, std::vector<std::string>& warnings, std::vector<std::string>& inputs)
      : s_(s), warnings_(warnings), inputs_(inputs) {}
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
      inputs_.push_back(file);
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
  std::vector<std::string>& inputs_;
  std::map<std::string, int32_t> by_name_, by_file_;
};

std::string rgb(const std::array<float, 3>& c) {
  char b[64];
  if (c[0] == c[1] && c[1] == c[2])
    std::snprintf(b, sizeof b, "%.3g", double(c[0]));
  else
    std::snprintf(b, sizeof b, "(%.3g, %.3g, %.3g)", double(c[0]), double(c[1]), double(c[2]));
  return b;
}

// How a material the diffuse solver reinterprets is read, in a phrase (empty for a plain diffuse
// one): thin glass with what passes, or a mostly specular one (a mirror, polished glass) whose
// reflection is read as its Kd, which may be near black.
std::string reading_of(const tinyobj::material_t& m, const Material& mat) {
  const std::array<float, 3> ks{float(m.specular[0]), float(m.specular[1]), float(m.specular[2])};
  const bool specular =
      luminance(ks) > 0.f && (luminance(ks) > luminance(mat.kd) || m.illum == 3 || m.illum == 5 || m.illum == 7);
  std::string how;
  if (mat.transmits())
    how = "is read as thin glass: " + rgb(mat.transmit) + " passes straight through (" +
          (transparent_illum(m.illum) ? "Tf with illum " + std::to_string(m.illum) : std::string("d")) +
          "), the rest reflects diffusely by Kd " + rgb(mat.kd);
  else if (specular)
    how = "is read as diffuse with Kd " + rgb(mat.kd);
  if (specular)
    how += "; its specular Ks " + rgb(ks) + " (illum " + std::to_string(m.illum) + ")" +
           (m.ior > 1.f && mat.transmits() ? " and refraction are" : " is") + " dropped" +
           (!mat.transmits() && !mat.emits() && luminance(mat.kd) < 0.05f ? ", so it reads near black" : "");
  return how;
}

// Kd must be a reflectance, Ke a non-negative radiance, d and Tf fractions. Thin transparency:
// a fraction 1 - d passes (dissolve), and of the rest, Tf passes where illum says transparent;
// what does not pass reflects by Kd (or map_Kd, which replaces Kd). Terms a diffuse solver does
// not use are named once in a warning.
void convert_materials(const std::string& path, const MtlReader& mtl, Scene& s, std::vector<std::string>& warnings,
                       std::vector<std::string>& inputs) {
  std::set<std::string> ignored;
  TextureTable textures(s, warnings, inputs);
  for (const tinyobj::material_t& m : mtl.materials) {
    Material mat;
    mat.name = m.name;
    const auto it = mtl.defined_at.find(m.name);
    const auto where = it != mtl.defined_at.end() ? it->second : std::make_pair(path, 0L);
    auto bad = [&](const std::string& what) {
      return InputError(where.first, where.second, "material '" + m.name + "': " + what);
    };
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
    if (const std::string how = reading_of(m, mat); !how.empty())
      warnings.push_back(where.first + ": material '" + m.name + "' " + how);
    if (nonzero3(m.specular)) ignored.insert("Ks");
    if (m.roughness != 0 || m.metallic != 0 || m.sheen != 0) ignored.insert("PBR terms");
    const std::pair<const std::string*, const char*> maps[] = {
        {&m.ambient_texname, "map_Ka"},   {&m.specular_texname, "map_Ks"},   {&m.specular_highlight_texname, "map_Ns"},
        {&m.bump_texname, "map_bump"},    {&m.displacement_texname, "disp"}, {&m.alpha_texname, "map_d"},
        {&m.reflection_texname, "refl"},  {&m.emissive_texname, "map_Ke"},   {&m.normal_texname, "norm"},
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

// ---- stage 4: meshes ------------------------------------------------------------------------

// One mesh per OBJ group and material: files such as the McGuire Cornell box mark objects by
// `usemtl` and put `g` after the faces it names. Each polygon is fanned (v0, vk, vk+1) with its
// material, from its indices alone (a split chosen by coordinates could change once the scene is
// moved or scaled); triangle indices are the OBJ's vertices.
void build_meshes(const std::string& path, const ObjFile& obj, Scene& s, std::vector<std::string>& warnings) {
  const uint32_t default_mat = static_cast<uint32_t>(s.materials.size());
  s.texcoords = obj.texcoords;
  bool used_default = false;
  for (const ObjGroup& g : obj.groups) {
    std::vector<ObjCorner> idx;
    std::vector<uint32_t> mat_of;
    size_t at = 0;
    for (size_t f = 0; f < g.sizes.size(); ++f) {
      int32_t mid = g.materials[f];
      if (mid < 0) mid = int32_t(default_mat), used_default = true;
      for (size_t k = 1; k + 1 < g.sizes[f]; ++k) {
        idx.push_back(g.corners[at]);
        idx.push_back(g.corners[at + k]);
        idx.push_back(g.corners[at + k + 1]);
        mat_of.push_back(uint32_t(mid));
      }
      at += g.sizes[f];
    }
    std::vector<uint32_t> order;  // materials in order of first appearance
    for (uint32_t m : mat_of)
      if (std::find(order.begin(), order.end(), m) == order.end()) order.push_back(m);
    for (uint32_t mat : order) {
      Mesh mesh;
      mesh.name = g.name.empty() ? "mesh" + std::to_string(s.meshes.size()) : g.name;
      if (order.size() > 1) mesh.name += ":" + (mat < default_mat ? s.materials[mat].name : std::string("(default)"));
      mesh.first_tri = static_cast<uint32_t>(s.triangles.size());
      const uint32_t mesh_id = static_cast<uint32_t>(s.meshes.size());
      for (size_t f = 0; f < mat_of.size(); ++f) {
        if (mat_of[f] != mat) continue;
        Triangle t;
        for (int k = 0; k < 3; ++k) {  // the parser checked every index
          t.v[k] = idx[3 * f + k].v;
          t.n[k] = idx[3 * f + k].vn;
          t.t[k] = idx[3 * f + k].vt;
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

// ---- stage 5: positions and normals --------------------------------------------------------

// Coordinates relative to the scene centre must stay within this: Embree skips geometry and
// rejects rays beyond 1.844e18 (its FLT_LARGE), the default camera stands 3.3 bounding radii from
// the centre, and squared distances must stay far from the float range.
constexpr double kMaxCoordinate = 1e17;
// ... and the geometry must span at least this, so that areas and squared radii stay normal floats.
constexpr double kMinExtent = 1e-18;

// The vertices the faces use become the scene's positions, in order of their OBJ index, relative
// to the centre of their bounding box; the centre and the bounding radius are theirs, so that a
// vertex no face names cannot move the scene or its tolerances. Triangles are renumbered.
void recentre_positions(const std::string& path, const std::string& text, const ObjFile& obj, Scene& s) {
  const size_t nv = obj.xyz.size() / 3;
  std::vector<uint32_t> remap(nv, UINT32_MAX);
  for (const Triangle& t : s.triangles)
    for (uint32_t v : t.v) remap[v] = 0;
  uint32_t used = 0;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < nv; ++i) {
    if (remap[i] == UINT32_MAX) continue;
    remap[i] = used++;
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], obj.xyz[3 * i + c]);
      hi[c] = std::max(hi[c], obj.xyz[3 * i + c]);
    }
  }
  for (int c = 0; c < 3; ++c) s.offset[c] = used ? 0.5 * (lo[c] + hi[c]) : 0.0;
  s.positions.resize(used);
  double r2 = 0;
  for (size_t i = 0; i < nv; ++i) {
    if (remap[i] == UINT32_MAX) continue;
    double q[3];
    for (int c = 0; c < 3; ++c) {
      q[c] = obj.xyz[3 * i + c] - s.offset[c];
      if (!(std::fabs(q[c]) <= kMaxCoordinate))
        throw InputError(path, line_of_element(text, "v", i),
                         "vertex lies " + short_number(std::fabs(q[c])) +
                             " from the centre of the geometry, beyond the 1e17 that float ray tracing can handle");
    }
    s.positions[remap[i]] = float3{float(q[0]), float(q[1]), float(q[2])};
    r2 = std::max(r2, q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
  }
  for (Triangle& t : s.triangles)
    for (uint32_t& v : t.v) v = remap[v];
  s.radius = float(std::sqrt(r2));
  if (used && !(std::sqrt(r2) >= kMinExtent))
    throw InputError(path, 0,
                     "the faces span less than 1e-18 units: too small for float arithmetic (scale the scene up)");
  // Normals are directions: normalised in double, so that `vn 1e30 0 0` is (1, 0, 0); a zero
  // normal stays zero and the sample mesh falls back to the crease rule.
  s.normals.resize(obj.nxyz.size() / 3);
  for (size_t i = 0; i < s.normals.size(); ++i) {
    const double* n = &obj.nxyz[3 * i];
    const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    s.normals[i] = l > 0 ? float3{float(n[0] / l), float(n[1] / l), float(n[2] / l)} : float3{0, 0, 0};
  }
}

// The file's `# tpde-camera` comment, unless it stands where rays cannot start (a warning).
void adopt_camera(const std::string& path, const ObjFile& obj, Scene& s, std::vector<std::string>& warnings) {
  if (!obj.camera) return;
  try {
    check_camera(s, *obj.camera);
    s.camera = obj.camera;
  } catch (const std::invalid_argument& e) {
    warnings.push_back(path + ":" + std::to_string(obj.camera_line) + ": tpde-camera comment ignored: " + e.what());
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
  res.inputs.push_back(path);
  MtlReader mtl(fs::path(path).parent_path());
  const ObjFile obj = parse_obj(path, text, mtl, res.warnings);
  mtl_warnings(path, mtl, res.warnings);
  res.inputs.insert(res.inputs.end(), mtl.read.begin(), mtl.read.end());
  convert_materials(path, mtl, s, res.warnings, res.inputs);
  build_meshes(path, obj, s, res.warnings);
  recentre_positions(path, text, obj, s);
  untextured_faces(path, s, res.warnings);
  check_geometry(path, s);
  adopt_camera(path, obj, s, res.warnings);
  return res;
}

}  // namespace tpde
