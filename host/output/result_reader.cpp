// Results read back for re-rendering (`tpde-cl render`): a PLY or glTF file as write_ply and
// write_gltf write it becomes a scene of one mesh, with a material per transmittance (opaque or
// thin glass), and a solution holding its vertices' irradiance and radiosity, both sides, the
// exposure its colours were made with and the view the solve kept (camera, image exposure). What
// the file does not hold (textures, which faces emit) the re-render does without: it shows each
// vertex's radiosity. Every count, offset and index in the
// file is checked against what it holds, and the file (and each file a glTF result names) is read
// once and capped at 2 GiB, so that a hostile result is an InputError naming the file.
#include <tpde/load.h>
#include <tpde/output.h>

#include <tiny_gltf.h>

#include <algorithm>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "output/mesh_values.h"
#include "output/ply_reader.h"
#include "output/result_reader.h"

namespace tpde {
namespace {

constexpr uint64_t kMaxBytes = uint64_t(2) << 30;  // 2 GiB a file, as the scene loaders cap theirs

// Where the positions are relative to a centre the file states (glTF's node translation): that
// centre and the floats as stored, so that the render traces the solve's very triangles.
struct StoredFrame {
  std::array<double, 3> offset;
  const std::vector<float>* positions;
};

// The one-mesh scene and the solution's arrays from world positions (double), triangles and the
// vertices' transmittances (empty: all opaque).
void assemble(const std::string& path, const std::vector<double>& world, const std::vector<float3>& normals,
              std::vector<std::array<uint32_t, 3>> tris, const std::vector<std::array<float, 3>>& transmit,
              SavedResult& r, const StoredFrame* frame = nullptr) {
  const size_t n = world.size() / 3;
  if (n == 0 || tris.empty()) throw InputError(path, 0, "the result holds no triangles");
  for (const auto& t : tris)
    for (uint32_t v : t)
      if (v >= n) throw InputError(path, 0, "a face names vertex " + std::to_string(v) + " of " + std::to_string(n));
  Scene& s = r.scene;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      const double x = world[3 * i + size_t(c)];
      if (!std::isfinite(x) || std::fabs(x) > 1e17)
        throw InputError(path, 0, "a vertex position is not finite or beyond 1e17");
      lo[c] = std::min(lo[c], x), hi[c] = std::max(hi[c], x);
    }
  for (int c = 0; c < 3; ++c) s.offset[size_t(c)] = frame ? frame->offset[size_t(c)] : 0.5 * (lo[c] + hi[c]);
  double r2 = 0;
  SampleMesh& m = r.solution.mesh;
  for (size_t i = 0; i < n; ++i) {
    const double q[3] = {world[3 * i] - s.offset[0], world[3 * i + 1] - s.offset[1], world[3 * i + 2] - s.offset[2]};
    s.positions.push_back(
        frame ? float3{(*frame->positions)[3 * i], (*frame->positions)[3 * i + 1], (*frame->positions)[3 * i + 2]}
              : float3{float(q[0]), float(q[1]), float(q[2])});
    r2 = std::max(r2, q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
  }
  s.radius = float(std::sqrt(r2));
  if (!(std::sqrt(r2) >= 1e-18))  // as the scene loaders refuse: cameras and rays cannot resolve it
    throw InputError(path, 0, "the result's vertices span less than 1e-18 units: too small for float arithmetic");
  // One material per distinct transmittance, in the order the vertices first name them.
  m.material.assign(n, 0);
  Material opaque;
  opaque.name = "result";
  s.materials.push_back(opaque);
  for (size_t v = 0; v < transmit.size(); ++v) {
    const std::array<float, 3>& t = transmit[v];
    for (float x : t)
      if (!(x >= 0.f && x <= 1.f))
        throw InputError(path, 0, "vertex " + std::to_string(v) + "'s transmittance is not in [0, 1]");
    if (t == std::array<float, 3>{0.f, 0.f, 0.f}) continue;
    uint32_t k = 1;
    while (k < s.materials.size() && s.materials[k].transmit != t) ++k;
    if (k == s.materials.size()) {
      Material glass;
      glass.name = "result glass " + std::to_string(k);
      glass.transmit = t;
      s.materials.push_back(glass);
    }
    m.material[v] = k;
  }
  for (uint32_t t = 0; t < tris.size(); ++t) {
    Triangle tri;
    tri.v = tris[t];
    tri.n = {-1, -1, -1};
    tri.material = m.material[tris[t][0]];  // as the render takes a face's material
    tri.mesh = 0;
    s.triangles.push_back(tri);
  }
  s.meshes.push_back(Mesh{"result", 0, uint32_t(tris.size())});
  m.pos = s.positions;
  m.nrm = normals;
  m.mesh.assign(n, 0);
  m.tris = std::move(tris);
  m.uv.assign(m.tris.size(), {});
  Solution& sol = r.solution;
  sol.two_sided.assign(n, 0);
  for (size_t v = 0; v < n; ++v)
    for (int c = 0; c < 3; ++c)
      if (sol.irradiance_back[v][size_t(c)] != 0 || sol.radiosity_back[v][size_t(c)] != 0) sol.two_sided[v] = 1;
}

// Whether every number of a per-vertex value (an RGB triple, or the SH's four of them) fits a float.
bool floats(const std::array<double, 3>& x) {
  return std::all_of(x.begin(), x.end(), [](double y) { return std::fabs(y) <= double(FLT_MAX); });
}
bool floats(const Solution::Sh1& x) {
  return std::all_of(x.begin(), x.end(), [](const auto& y) { return floats(y); });
}

// Throws, naming the vertex, where a value of `a` does not fit a float: "vertex V's <what>".
template <class T>
void require_floats(const std::string& path, const std::vector<T>& a, const std::string& what) {
  for (size_t v = 0; v < a.size(); ++v)
    if (!floats(a[v])) throw InputError(path, 0, "vertex " + std::to_string(v) + "'s " + what);
}

// The values a re-render can use: finite and within float range, as write_ply and write_gltf write them.
void check_values(const std::string& path, const SavedResult& r) {
  const Solution& s = r.solution;
  require_floats(path, s.irradiance, "irradiance is not a finite float");
  require_floats(path, s.radiosity, "radiosity is not a finite float");
  require_floats(path, s.irradiance_back, "back irradiance is not a finite float");
  require_floats(path, s.radiosity_back, "back radiosity is not a finite float");
  // The light groups' too: a re-mix adds them up into the total.
  for (const Solution::Group& g : s.groups)
    for (const auto* a : {&g.irradiance, &g.irradiance_back, &g.irradiance_stderr, &g.irradiance_stderr_back,
                          &g.radiosity, &g.radiosity_back})
      require_floats(path, *a, "light group '" + g.name + "' is not a finite float");
  require_floats(path, s.sh, "spherical harmonics are not finite floats");
  require_floats(path, s.sh_back, "spherical harmonics are not finite floats");
  for (size_t v = 0; v < s.mesh.nrm.size(); ++v) {
    const float3& n = s.mesh.nrm[v];
    if (!std::isfinite(n.x) || !std::isfinite(n.y) || !std::isfinite(n.z))
      throw InputError(path, 0, "vertex " + std::to_string(v) + "'s normal is not finite");
  }
}

// An exposure the file holds, kept where --exposure would accept it (else the automatic one).
double saved_exposure(double x) { return x >= 1e-30 && x <= 1e30 ? x : 0.0; }

SavedResult read_ply_result(const std::string& path) {
  const PlyFile f = read_ply(path, "result PLY");
  SavedResult r;
  const char* need[] = {
      "x",           "y",           "z",          "nx", "ny", "nz", "irradiance_r", "irradiance_g", "irradiance_b",
      "radiosity_r", "radiosity_g", "radiosity_b"};
  for (const char* p : need)
    if (!f.has_vertex_property(p))
      throw InputError(path, 0, std::string("not a tpde-cl result: no vertex property '") + p + "'");
  const char* ch[3] = {"r", "g", "b"};
  int backs = 0;  // the back side is all six properties or none
  for (const char* q : {"back_irradiance_", "back_radiosity_"})
    for (const char* c : ch) backs += f.has_vertex_property(std::string(q) + c);
  if (backs != 0 && backs != 6)
    throw InputError(path, 0, "not a tpde-cl result: some back_irradiance/back_radiosity properties but not all six");
  const bool back = backs == 6;
  // One vertex element (ply_reader refuses a second), so every column holds its count.
  const size_t n = f.element("vertex")->count;
  auto col = [&](const std::string& name) -> const std::vector<double>& { return f.vertex.at(name); };
  std::vector<double> world(3 * n);
  std::vector<float3> nrm(n);
  Solution& sol = r.solution;
  sol.irradiance.resize(n), sol.radiosity.resize(n), sol.irradiance_back.resize(n), sol.radiosity_back.resize(n);
  for (int c = 0; c < 3; ++c) {
    const std::vector<double>& x = col(std::string(1, "xyz"[c]));
    const std::vector<double>& e = col(std::string("irradiance_") + ch[c]);
    const std::vector<double>& b = col(std::string("radiosity_") + ch[c]);
    for (size_t v = 0; v < n; ++v) {
      world[3 * v + size_t(c)] = x[v];
      sol.irradiance[v][size_t(c)] = e[v];
      sol.radiosity[v][size_t(c)] = b[v];
    }
    if (back) {
      const std::vector<double>& be = col(std::string("back_irradiance_") + ch[c]);
      const std::vector<double>& bb = col(std::string("back_radiosity_") + ch[c]);
      for (size_t v = 0; v < n; ++v)
        sol.irradiance_back[v][size_t(c)] = be[v], sol.radiosity_back[v][size_t(c)] = bb[v];
    }
  }
  // prefix + r, g and b into out where the file has all three (else out is left as it is);
  // returns how many of the three it has.
  auto channels = [&](const std::string& q, std::vector<std::array<double, 3>>& out) {
    int have = 0;
    for (const char* c : ch) have += f.has_vertex_property(q + c);
    if (have < 3) return have;
    out.resize(n);
    for (int c = 0; c < 3; ++c) {
      const std::vector<double>& s = col(q + ch[c]);
      for (size_t v = 0; v < n; ++v) out[v][size_t(c)] = s[v];
    }
    return have;
  };
  // The standard errors and biases where the file has them (all three channels of a side, or that
  // side's are left empty).
  channels("irradiance_stderr_", sol.irradiance_stderr);
  channels("back_irradiance_stderr_", sol.irradiance_stderr_back);
  if (f.has_vertex_property("disc_radius")) {
    const std::vector<double>& r = col("disc_radius");
    sol.disc_radius.assign(r.begin(), r.end());
  }
  channels("irradiance_bias_", sol.irradiance_bias);
  channels("back_irradiance_bias_", sol.irradiance_bias_back);
  // The spherical harmonics (--sh): all of write_ply's sh_columns (front's, then back's; four
  // coefficients of three channels each), or none.
  {
    const std::vector<std::string> names = sh_columns();
    const size_t have = size_t(
        std::count_if(names.begin(), names.end(), [&](const std::string& q) { return f.has_vertex_property(q); }));
    if (have != 0 && have != names.size())
      throw InputError(path, 0,
                       "not a tpde-cl result: some sh1_* properties but not all " + std::to_string(names.size()));
    if (have) sol.sh.resize(n), sol.sh_back.resize(n);
    for (size_t i = 0; i < have; ++i) {
      std::vector<Solution::Sh1>& out = i < 12 ? sol.sh : sol.sh_back;
      const std::vector<double>& x = col(names[i]);
      for (size_t v = 0; v < n; ++v) out[v][i / 3 % 4][i % 3] = x[v];
    }
  }
  const std::vector<double>&nx = col("nx"), &ny = col("ny"), &nz = col("nz");
  for (size_t v = 0; v < n; ++v) nrm[v] = float3{float(nx[v]), float(ny[v]), float(nz[v])};
  std::vector<std::array<uint32_t, 3>> tris;
  for (size_t i = 0; i < f.faces.size(); ++i) {
    const auto& face = f.faces[i];
    for (int64_t k : face)
      if (k < 0 || uint64_t(k) >= n)
        throw InputError(
            path, 0, "face " + std::to_string(i) + " names vertex " + std::to_string(k) + " of " + std::to_string(n));
    for (size_t k = 1; k + 1 < face.size(); ++k)  // fanned, as write_ply writes triangles
      tris.push_back({uint32_t(face[0]), uint32_t(face[k]), uint32_t(face[k + 1])});
  }
  for (const std::string& c : f.comments) {
    std::istringstream in(c);
    std::string key;
    double x = 0;
    if (in >> key && key == "camera") {
      std::string rest;
      std::getline(in, rest);
      try {
        r.scene.camera = parse_camera(rest.substr(std::min(rest.size(), rest.find_first_not_of(" \t"))));
      } catch (const std::invalid_argument&) {  // not ours: the default view instead
      }
    } else if (key == "exposure" && in >> x) {
      r.exposure = saved_exposure(x);
    } else if (key == "image_exposure" && in >> x) {
      r.image_exposure = saved_exposure(x);
    } else if (key == "light_groups") {
      // The groups' columns (write_ply): all eighteen of each group the comment names.
      for (std::string name; in >> name;) {
        Solution::Group& g = sol.groups.emplace_back();
        g.name = name;
        const char* q[6] = {"irradiance_", "back_irradiance_", "irradiance_stderr_", "back_irradiance_stderr_",
                            "radiosity_",  "back_radiosity_"};
        std::vector<std::array<double, 3>>* a[6] = {&g.irradiance,        &g.irradiance_back,
                                                    &g.irradiance_stderr, &g.irradiance_stderr_back,
                                                    &g.radiosity,         &g.radiosity_back};
        for (int k = 0; k < 6; ++k)
          if (channels(q[k] + name + "_", *a[k]) != 3)
            throw InputError(path, 0,
                             "not a tpde-cl result: light group '" + name + "' has no " + q[k] + name + "_r/g/b");
      }
    }
  }
  std::vector<std::array<double, 3>> transmittance;
  const int have = channels("transmittance_", transmittance);
  if (have != 0 && have != 3)
    throw InputError(path, 0, "not a tpde-cl result: some transmittance_r/g/b properties but not all three");
  std::vector<std::array<float, 3>> transmit(transmittance.size());
  for (size_t v = 0; v < transmit.size(); ++v)
    transmit[v] = {float(transmittance[v][0]), float(transmittance[v][1]), float(transmittance[v][2])};
  assemble(path, world, nrm, std::move(tris), transmit, r);
  check_values(path, r);
  return r;
}

// ---- glTF ----------------------------------------------------------------------------------

// The files tinygltf reads for a result (its buffers and images), recorded as outputs must not
// name them, and capped as the result itself is.
struct FileReads {
  std::vector<std::string>* paths;
  std::string over_cap;  // the first file past the cap: every later read fails at once
};

bool read_capped(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  FileReads& reads = *static_cast<FileReads*>(user);
  reads.paths->push_back(path);
  if (!reads.over_cap.empty()) return *err = "not read after " + reads.over_cap, false;
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!std::filesystem::is_regular_file(st)) {  // a device or a pipe: no file a result writes, and maybe endless
    reads.over_cap = path;
    return *err = "not a regular file", false;
  }
  if (std::filesystem::file_size(path, ec) > kMaxBytes) {
    reads.over_cap = path;
    return *err = "larger than 2 GiB", false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return *err = "cannot be read", false;
  out->clear();
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    out->insert(out->end(), buf, buf + in.gcount());
    if (out->size() > kMaxBytes) {
      reads.over_cap = path;
      out->clear();
      return *err = "larger than 2 GiB", false;
    }
  }
  return true;
}

// Images are not part of a re-render: they are read (so outputs cannot replace them) but not decoded.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

// The whole result file, read once (a pipe works), capped like the scene files.
std::string read_whole(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, 0, "is a folder, not a result file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, std::string("cannot be read (") + std::strerror(errno) + ")");
  std::string data;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    const bool first = data.empty();
    data.append(buf, size_t(in.gcount()));
    // glTF begins with "glTF" or, after white space or a BOM, "{": anything else (/dev/zero) stops here.
    const size_t at = first ? data.find_first_not_of(" \t\r\n") : 0;
    if (first && data.compare(0, 4, "glTF") != 0 && data.compare(0, 3, "\xEF\xBB\xBF") != 0 &&
        (at == std::string::npos || data[at] != '{') && data.size() >= 4)
      throw InputError(path, 0, "not a readable glTF 2.0 file: it begins with neither 'glTF' nor '{'");
    if (data.size() > kMaxBytes)
      throw InputError(path, 0, "larger than the 2 GiB a result file may have (an endless input?)");
  }
  return data;
}

// Where accessor `index` (`what`) lies in its buffer: `count` elements of `size` bytes, `stride`
// apart, every one within its buffer view and its buffer; checked with no sum or product that can wrap.
struct Span {
  const unsigned char* at;
  size_t count, stride;
};

Span accessor_span(const std::string& path, const tinygltf::Model& g, int index, const std::string& what, int type,
                   const std::vector<int>& components, bool strided) {
  auto fail = [&](const std::string& why) -> Span {
    throw InputError(path, 0, what + " (accessor " + std::to_string(index) + "): " + why);
  };
  if (index < 0 || size_t(index) >= g.accessors.size()) fail("does not exist");
  const tinygltf::Accessor& a = g.accessors[size_t(index)];
  if (a.type != type || std::find(components.begin(), components.end(), a.componentType) == components.end())
    fail("not of the type a tpde-cl result has");
  if (a.sparse.isSparse) fail("sparse accessors are not read");
  if (a.bufferView < 0 || size_t(a.bufferView) >= g.bufferViews.size()) fail("names a missing buffer view");
  const tinygltf::BufferView& v = g.bufferViews[size_t(a.bufferView)];
  if (v.buffer < 0 || size_t(v.buffer) >= g.buffers.size()) fail("its buffer view names a missing buffer");
  const std::vector<unsigned char>& buf = g.buffers[size_t(v.buffer)].data;
  const size_t size = size_t(tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType))) *
                      size_t(tinygltf::GetNumComponentsInType(uint32_t(a.type)));
  const size_t stride = v.byteStride ? v.byteStride : size;
  if (stride < size || (!strided && stride != size))
    fail("its buffer view's byteStride " + std::to_string(v.byteStride) + " is not read");
  if (v.byteOffset > buf.size() || v.byteLength > buf.size() - v.byteOffset)
    fail("its buffer view reaches beyond its buffer");
  if (a.byteOffset > v.byteLength) fail("its byteOffset reaches beyond its buffer view");
  const size_t room = v.byteLength - a.byteOffset;
  if (a.count > 0 && (room < size || (a.count - 1) > (room - size) / stride))
    fail(std::to_string(a.count) + " elements reach beyond its buffer view");
  return Span{buf.data() + v.byteOffset + a.byteOffset, a.count, stride};
}

// A float VEC3 attribute of the glTF result (write_gltf's layout: tightly packed or strided), of
// `count` elements unless count is 0; empty where the primitive has none.
std::vector<float> vec3(const std::string& path, const tinygltf::Model& g, const tinygltf::Primitive& p,
                        const std::string& name, size_t count) {
  const auto it = p.attributes.find(name);
  if (it == p.attributes.end()) return {};
  const Span s = accessor_span(path, g, it->second, name, TINYGLTF_TYPE_VEC3, {TINYGLTF_COMPONENT_TYPE_FLOAT}, true);
  if (count && s.count != count)
    throw InputError(path, 0,
                     name + " has " + std::to_string(s.count) + " elements, POSITION " + std::to_string(count));
  std::vector<float> out(3 * s.count);
  for (size_t i = 0; i < s.count; ++i) std::memcpy(&out[3 * i], s.at + i * s.stride, 12);
  return out;
}

SavedResult read_gltf_result(const std::string& path, std::vector<std::string>& inputs) {
  const std::string data = read_whole(path);
  tinygltf::Model g;
  tinygltf::TinyGLTF loader;
  FileReads reads{&inputs, {}};
  loader.SetFsCallbacks(tinygltf::FsCallbacks{&tinygltf::FileExists, &tinygltf::ExpandFilePath, &read_capped,
                                              &tinygltf::WriteWholeFile, &reads});
  loader.SetImageLoader(&skip_image, nullptr);
  std::string err, warn;
  const std::string dir = std::filesystem::path(path).parent_path().string();
  const bool binary = data.size() >= 4 && data.compare(0, 4, "glTF") == 0;
  const bool ok =
      binary ? loader.LoadBinaryFromMemory(&g, &err, &warn, reinterpret_cast<const unsigned char*>(data.data()),
                                           unsigned(data.size()), dir)
             : loader.LoadASCIIFromString(&g, &err, &warn, data.data(), unsigned(data.size()), dir);
  if (!reads.over_cap.empty())
    throw InputError(reads.over_cap, 0, "named by " + path + ": not a regular file of at most 2 GiB");
  if (!ok) throw InputError(path, 0, "not a readable glTF 2.0 file: " + err.substr(0, err.find('\n')));
  if (g.meshes.size() != 1 || g.meshes[0].primitives.size() != 1 || g.nodes.empty() || g.nodes[0].mesh != 0)
    throw InputError(path, 0, "not a tpde-cl result: expected one mesh of one primitive, in the first node");
  const tinygltf::Node& node = g.nodes[0];
  if (!node.matrix.empty() || !node.rotation.empty() || !node.scale.empty() || !node.children.empty())
    throw InputError(path, 0, "not a tpde-cl result: its node has a transform other than a translation");
  const tinygltf::Primitive& p = g.meshes[0].primitives[0];
  if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != -1)
    throw InputError(path, 0, "not a tpde-cl result: not triangles");
  const std::vector<float> pos = vec3(path, g, p, "POSITION", 0);
  const size_t n = pos.size() / 3;
  if (n == 0) throw InputError(path, 0, "not a tpde-cl result: no POSITION vertices");
  const std::vector<float> nrm = vec3(path, g, p, "NORMAL", n), irr = vec3(path, g, p, "_IRRADIANCE", n),
                           rad = vec3(path, g, p, "_RADIOSITY", n), birr = vec3(path, g, p, "_BACK_IRRADIANCE", n),
                           brad = vec3(path, g, p, "_BACK_RADIOSITY", n), tr = vec3(path, g, p, "_TRANSMITTANCE", n);
  if (nrm.empty() || irr.empty() || rad.empty())
    throw InputError(path, 0, "not a tpde-cl result: it needs POSITION, NORMAL, _IRRADIANCE and _RADIOSITY");
  if (birr.empty() != brad.empty())
    throw InputError(path, 0, "not a tpde-cl result: one of _BACK_IRRADIANCE and _BACK_RADIOSITY without the other");
  const std::vector<double>& t = node.translation;
  SavedResult r;
  Solution& sol = r.solution;
  sol.irradiance.resize(n), sol.radiosity.resize(n), sol.irradiance_back.resize(n), sol.radiosity_back.resize(n);
  std::vector<double> world(3 * n);
  std::vector<float3> normals(n);
  for (size_t v = 0; v < n; ++v) {
    for (size_t c = 0; c < 3; ++c) {
      world[3 * v + c] = double(pos[3 * v + c]) + (t.size() == 3 ? t[c] : 0.0);
      sol.irradiance[v][c] = irr[3 * v + c];
      sol.radiosity[v][c] = rad[3 * v + c];
      sol.irradiance_back[v][c] = birr.empty() ? 0.0 : birr[3 * v + c];
      sol.radiosity_back[v][c] = brad.empty() ? 0.0 : brad[3 * v + c];
    }
    normals[v] = float3{nrm[3 * v], nrm[3 * v + 1], nrm[3 * v + 2]};
  }
  if (p.indices < 0) throw InputError(path, 0, "not a tpde-cl result: no indices");
  const Span ix = accessor_span(path, g, p.indices, "indices", TINYGLTF_TYPE_SCALAR,
                                {TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                 TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE},
                                false);
  if (ix.count % 3)
    throw InputError(path, 0, "indices: " + std::to_string(ix.count) + " is not a whole number of triangles");
  std::vector<std::array<uint32_t, 3>> tris(ix.count / 3);
  for (size_t i = 0; i < ix.count; ++i) {
    const unsigned char* q = ix.at + i * ix.stride;
    uint32_t k = 0;
    if (ix.stride == 4)
      std::memcpy(&k, q, 4);
    else if (ix.stride == 2)
      k = uint32_t(q[0] | q[1] << 8);
    else
      k = q[0];
    if (k >= n)
      throw InputError(
          path, 0,
          "indices: element " + std::to_string(i) + " names vertex " + std::to_string(k) + " of " + std::to_string(n));
    tris[i / 3][i % 3] = k;
  }
  if (g.asset.extras.Has("tpde_exposure") && g.asset.extras.Get("tpde_exposure").IsNumber())
    r.exposure = saved_exposure(g.asset.extras.Get("tpde_exposure").GetNumberAsDouble());
  if (g.asset.extras.Has("tpde_image_exposure") && g.asset.extras.Get("tpde_image_exposure").IsNumber())
    r.image_exposure = saved_exposure(g.asset.extras.Get("tpde_image_exposure").GetNumberAsDouble());
  if (g.asset.extras.Has("tpde_camera") && g.asset.extras.Get("tpde_camera").IsString()) {
    try {
      r.scene.camera = parse_camera(g.asset.extras.Get("tpde_camera").Get<std::string>());
    } catch (const std::invalid_argument&) {
    }
  }
  // The light groups the asset's extras name, each from its attributes (write_gltf).
  if (g.asset.extras.Has("tpde_light_groups") && g.asset.extras.Get("tpde_light_groups").IsArray()) {
    const tinygltf::Value& names = g.asset.extras.Get("tpde_light_groups");
    for (size_t k = 0; k < names.ArrayLen(); ++k) {
      if (!names.Get(int(k)).IsString())
        throw InputError(path, 0, "not a tpde-cl result: a light group name is no text");
      Solution::Group& lg = sol.groups.emplace_back();
      lg.name = names.Get(int(k)).Get<std::string>();
      std::string up = lg.name;
      for (char& c : up) c = char(std::toupper(static_cast<unsigned char>(c)));
      const char* q[6] = {"_IRRADIANCE_", "_BACK_IRRADIANCE_", "_IRRADIANCE_STDERR_", "_BACK_IRRADIANCE_STDERR_",
                          "_RADIOSITY_",  "_BACK_RADIOSITY_"};
      std::vector<std::array<double, 3>>* a[6] = {&lg.irradiance,        &lg.irradiance_back,
                                                  &lg.irradiance_stderr, &lg.irradiance_stderr_back,
                                                  &lg.radiosity,         &lg.radiosity_back};
      for (int j = 0; j < 6; ++j) {
        const std::vector<float> x = vec3(path, g, p, q[j] + up, n);
        const bool back = j == 1 || j == 3 || j == 5;
        if (x.empty() && !(back && birr.empty()))
          throw InputError(path, 0, "not a tpde-cl result: light group '" + lg.name + "' has no " + q[j] + up);
        a[j]->assign(n, {0, 0, 0});
        for (size_t v = 0; v < n && !x.empty(); ++v)
          for (size_t c = 0; c < 3; ++c) (*a[j])[v][c] = x[3 * v + c];
      }
    }
  }
  // The spherical harmonics (--sh): all four of the front or none, and the back's where the file
  // has backs (write_gltf writes them together).
  for (int side = 0; side < 2; ++side) {
    std::vector<std::vector<float>> x(4);
    int have = 0;
    for (int k = 0; k < 4; ++k)
      have +=
          !(x[size_t(k)] = vec3(path, g, p, std::string(side ? "_BACK" : "") + "_SH1_" + std::to_string(k), n)).empty();
    const bool wanted = side == 0 ? have > 0 : !sol.sh.empty() && !birr.empty();
    if (have != (wanted ? 4 : 0))
      throw InputError(
          path, 0,
          std::string("not a tpde-cl result: ") + (side ? "_BACK_SH1_0 .. 3" : "_SH1_0 .. 3") + " are not all there");
    if (side == 1 && !sol.sh.empty()) sol.sh_back.assign(n, {});
    std::vector<Solution::Sh1>& out = side ? sol.sh_back : sol.sh;
    for (int k = 0; k < 4 && have; ++k) {
      out.resize(n);
      for (size_t v = 0; v < n; ++v)
        for (size_t c = 0; c < 3; ++c) out[v][size_t(k)][c] = x[size_t(k)][3 * v + c];
    }
  }
  std::vector<std::array<float, 3>> transmit(tr.size() / 3);
  for (size_t v = 0; v < transmit.size(); ++v) transmit[v] = {tr[3 * v], tr[3 * v + 1], tr[3 * v + 2]};
  const StoredFrame frame{{t.size() == 3 ? t[0] : 0.0, t.size() == 3 ? t[1] : 0.0, t.size() == 3 ? t[2] : 0.0}, &pos};
  assemble(path, world, normals, std::move(tris), transmit, r, &frame);
  check_values(path, r);
  return r;
}

}  // namespace

SavedResult read_result(const std::string& path, std::vector<std::string>& inputs) {
  inputs.assign(1, path);
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".glb" || ext == ".gltf") return read_gltf_result(path, inputs);
  return read_ply_result(path);
}

SavedResult read_result(const std::string& path) {
  std::vector<std::string> inputs;
  return read_result(path, inputs);
}

}  // namespace tpde
