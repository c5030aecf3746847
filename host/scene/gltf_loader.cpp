// glTF 2.0 scenes (.gltf with its buffers and images, or .glb) through tinygltf: the default
// scene's node tree with its transforms applied, one mesh per triangle primitive, and materials as
// this tool reads them: baseColorFactor (times baseColorTexture) as Kd, emissiveFactor times
// KHR_materials_emissive_strength as Ke. Accessors are read with their strides and checked against
// their buffers; anything that cannot be read right is an InputError naming the file and the
// glTF object ("meshes[2].primitives[0]: ..."), the JSON checked first (gltf_validate.cpp).
#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <tpde/load.h>
#include <tpde/output.h>

#include "scene/gltf_validate.h"
#include "scene/texture.h"

namespace tpde {
namespace {

namespace fs = std::filesystem;
using Mat4 = std::array<double, 16>;  // column-major, as glTF

constexpr Mat4 kIdentity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
constexpr double kMaxCoordinate = 1e17;  // as for OBJ scenes (obj_loader.cpp)
constexpr uint64_t kMaxBytes = uint64_t(2) << 30;
// The node tree may place a mesh many times; its instances may hold at most what a 2 GiB file
// holds without instancing: triangles of 32-bit indices, vertices of float positions.
constexpr uint64_t kMaxTriangles = kMaxBytes / 12, kMaxVertices = kMaxBytes / 12;

Mat4 mul(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row)
      for (int k = 0; k < 4; ++k) r[size_t(4 * c + row)] += a[size_t(4 * k + row)] * b[size_t(4 * c + k)];
  return r;
}

// A node's local matrix: `matrix`, or translation * rotation * scale.
Mat4 local_matrix(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) {
    Mat4 m;
    std::copy(n.matrix.begin(), n.matrix.end(), m.begin());
    return m;
  }
  const double t[3] = {n.translation.size() == 3 ? n.translation[0] : 0,
                       n.translation.size() == 3 ? n.translation[1] : 0,
                       n.translation.size() == 3 ? n.translation[2] : 0};
  const double s[3] = {n.scale.size() == 3 ? n.scale[0] : 1, n.scale.size() == 3 ? n.scale[1] : 1,
                       n.scale.size() == 3 ? n.scale[2] : 1};
  double x = 0, y = 0, z = 0, w = 1;
  if (n.rotation.size() == 4) x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
  // Normalised, so that a quaternion the JSON check let through (length within 1e-3 of 1) only rotates.
  if (const double l2 = x * x + y * y + z * z + w * w; l2 != 1) {
    const double l = std::sqrt(l2);
    x /= l, y /= l, z /= l, w /= l;
  }
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                       2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                       2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};  // columns
  Mat4 m{};
  for (int c = 0; c < 3; ++c)
    for (int row = 0; row < 3; ++row) m[size_t(4 * c + row)] = r[3 * c + row] * s[c];
  m[12] = t[0], m[13] = t[1], m[14] = t[2], m[15] = 1;
  return m;
}

double det3(const Mat4& m) {
  return m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) + m[8] * (m[1] * m[6] - m[5] * m[2]);
}

// The whole file, read once (a pipe works), capped like the text inputs.
std::string read_binary(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path, 0, "is a folder, not a scene file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open: " + std::string(std::strerror(errno)));
  std::string data;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    data.append(buf, size_t(in.gcount()));
    if (data.size() > kMaxBytes) throw InputError(path, 0, "larger than 2 GiB");
  }
  return data;
}

// One glTF file's conversion; `where` names the object being read in messages.
class GltfReader {
 public:
  GltfReader(const std::string& path, const tinygltf::Model& g, LoadResult& res)
      : path_(path), g_(g), res_(res), s_(res.scene) {}

  void run() {
    materials();
    std::vector<int> roots;
    int scene = g_.defaultScene >= 0 ? g_.defaultScene : 0;
    if (!g_.scenes.empty()) {
      if (size_t(scene) >= g_.scenes.size())
        fail("scene", "the default scene " + std::to_string(scene) + " does not exist");
      roots = g_.scenes[size_t(scene)].nodes;
    } else {  // no scenes: every node that is no other's child
      std::vector<bool> child(g_.nodes.size(), false);
      for (const auto& n : g_.nodes)
        for (int c : n.children)
          if (c >= 0 && size_t(c) < child.size()) child[size_t(c)] = true;
      for (size_t n = 0; n < g_.nodes.size(); ++n)
        if (!child[n]) roots.push_back(int(n));
    }
    count_instances(roots);
    for (int n : roots) node(n, kIdentity, 0);
    if (s_.triangles.empty()) throw InputError(path_, 0, "no geometry: the glTF scene has no triangle primitives");
    recentre();
  }

 private:
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw InputError(path_, 0, where + ": " + what);
  }

  // ---- materials: one per glTF material, and the default for primitives without one -----------

  void materials() {
    for (size_t i = 0; i < g_.materials.size(); ++i) {
      const tinygltf::Material& gm = g_.materials[i];
      const std::string where = "materials[" + std::to_string(i) + "]";
      Material m;
      m.name = gm.name.empty() ? where : gm.name;
      const auto& f = gm.pbrMetallicRoughness.baseColorFactor;
      for (int c = 0; c < 3; ++c) {
        m.kd[c] = f.size() == 4 ? float(f[size_t(c)]) : 1.f;
        if (!(m.kd[c] >= 0.f && m.kd[c] <= 1.f)) fail(where, "baseColorFactor must lie in [0, 1]");
      }
      double strength = 1;
      const auto ext = gm.extensions.find("KHR_materials_emissive_strength");
      if (ext != gm.extensions.end() && ext->second.Has("emissiveStrength"))
        strength = ext->second.Get("emissiveStrength").GetNumberAsDouble();
      for (int c = 0; c < 3; ++c) {
        const double ke = (gm.emissiveFactor.size() == 3 ? gm.emissiveFactor[size_t(c)] : 0.0) * strength;
        if (!(ke == 0 || (ke >= 1.2e-38 && ke <= 1e38)))
          fail(where, "emissiveFactor times emissiveStrength must be 0 or from 1.2e-38 to 1e38");
        m.ke[c] = float(ke);
      }
      const int tex = gm.pbrMetallicRoughness.baseColorTexture.index;
      if (tex >= 0) m.kd_map = texture(where, tex, m.kd);
      if (gm.pbrMetallicRoughness.baseColorTexture.texCoord > 0 && m.kd_map >= 0) {
        res_.warnings.push_back(path_ + ": " + where + ": baseColorTexture uses TEXCOORD_" +
                                std::to_string(gm.pbrMetallicRoughness.baseColorTexture.texCoord) +
                                ", only TEXCOORD_0 is read: the texture's mean is used");
        m.kd = s_.textures[size_t(m.kd_map)].mean;
        m.kd_map = -1;
      }
      s_.materials.push_back(m);
    }
  }

  // The base colour texture times its factor, as a Texture of sRGB texels; -1 (a warning, the
  // factor used) when its image was not decoded.
  int texture(const std::string& where, int index, const std::array<float, 3>& factor) {
    if (size_t(index) >= g_.textures.size()) fail(where, "baseColorTexture names a missing texture");
    const int source = g_.textures[size_t(index)].source;
    if (source < 0 || size_t(source) >= g_.images.size()) fail(where, "the base colour texture has no image");
    const tinygltf::Image& im = g_.images[size_t(source)];
    if (im.image.empty() || im.bits != 8 || im.component < 3 || im.width < 1 || im.height < 1 ||
        im.image.size() != size_t(im.width) * size_t(im.height) * size_t(im.component)) {
      res_.warnings.push_back(path_ + ": " + where + ": its base colour image '" + im.uri + im.name +
                              "' was not decoded as 8-bit RGB: baseColorFactor is used");
      return -1;
    }
    std::vector<uint8_t> srgb(size_t(im.width) * size_t(im.height) * 3);
    const bool scaled = factor != std::array<float, 3>{1.f, 1.f, 1.f};
    for (size_t p = 0; p < srgb.size() / 3; ++p)
      for (int c = 0; c < 3; ++c) {
        const uint8_t code = im.image[p * size_t(im.component) + size_t(c)];
        if (!scaled) {
          srgb[3 * p + size_t(c)] = code;
          continue;
        }
        // Scaled in linear light, encoded back (the 8-bit texels the renderer and tracer read).
        const double x = srgb_to_linear(code) * factor[size_t(c)];
        const double e = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
        srgb[3 * p + size_t(c)] = uint8_t(std::lround(std::clamp(e, 0.0, 1.0) * 255.0));
      }
    s_.textures.push_back(make_texture(im.width, im.height, std::move(srgb), im.uri.empty() ? where : im.uri));
    return int(s_.textures.size() - 1);
  }

  uint32_t default_material() {
    if (default_material_ < 0) {
      Material m;
      m.name = "(default)";
      m.kd = {0.5f, 0.5f, 0.5f};
      s_.materials.push_back(m);
      default_material_ = int(s_.materials.size() - 1);
      res_.warnings.push_back(path_ + ": primitives without a material get a grey default (Kd 0.5)");
    }
    return uint32_t(default_material_);
  }

  // ---- the node tree -------------------------------------------------------------------------

  // The triangles and vertices the tree places, from the accessors' counts, refused beyond the
  // caps before anything is expanded (the JSON check has made the nodes disjoint trees).
  void count_instances(const std::vector<int>& roots) const {
    uint64_t triangles = 0, vertices = 0, instances = 0;
    std::vector<int> stack(roots.rbegin(), roots.rend());
    while (!stack.empty()) {
      const int index = stack.back();
      stack.pop_back();
      if (index < 0 || size_t(index) >= g_.nodes.size()) continue;  // node() names it
      const tinygltf::Node& n = g_.nodes[size_t(index)];
      stack.insert(stack.end(), n.children.rbegin(), n.children.rend());
      if (n.mesh < 0 || size_t(n.mesh) >= g_.meshes.size()) continue;
      ++instances;
      for (const tinygltf::Primitive& p : g_.meshes[size_t(n.mesh)].primitives) {
        const auto pos = p.attributes.find("POSITION");
        if ((p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != -1) || pos == p.attributes.end()) continue;
        const auto count = [&](int a) {
          return a >= 0 && size_t(a) < g_.accessors.size() ? uint64_t(g_.accessors[size_t(a)].count) : 0;
        };
        vertices += count(pos->second);
        triangles += count(p.indices >= 0 ? p.indices : pos->second) / 3;
        if (triangles > kMaxTriangles || vertices > kMaxVertices)
          throw InputError(path_, 0,
                           "the default scene places more than " + std::to_string(kMaxTriangles) + " triangles or " +
                               std::to_string(kMaxVertices) + " vertices (at " + std::to_string(instances) +
                               " mesh instances), more than a 2 GiB file holds");
      }
    }
  }

  void node(int index, const Mat4& parent, int depth) {
    const std::string where = "nodes[" + std::to_string(index) + "]";
    if (index < 0 || size_t(index) >= g_.nodes.size()) fail(where, "does not exist");
    if (depth > 256) fail(where, "the node tree is deeper than 256");
    const tinygltf::Node& n = g_.nodes[size_t(index)];
    const Mat4 m = mul(parent, local_matrix(n));
    for (double x : m)
      if (!std::isfinite(x)) fail(where, "its transform is not finite");
    if (n.mesh >= 0) mesh(n.mesh, m);
    if (n.camera >= 0 && !s_.camera) camera(n.camera, m);
    for (int c : n.children) node(c, m, depth + 1);
  }

  // The first perspective camera of the scene becomes its default view (looking along -z, y up).
  void camera(int index, const Mat4& m) {
    if (size_t(index) >= g_.cameras.size() || g_.cameras[size_t(index)].type != "perspective") return;
    const double yfov = g_.cameras[size_t(index)].perspective.yfov * 180.0 / M_PI;
    if (!(yfov > 0 && yfov < 180)) return;
    Camera c;
    c.eye = float3{float(m[12]), float(m[13]), float(m[14])};
    c.target = float3{float(m[12] - m[8]), float(m[13] - m[9]), float(m[14] - m[10])};
    c.up = float3{float(m[4]), float(m[5]), float(m[6])};
    c.fov_degrees = float(yfov);
    pending_camera_ = c;
  }

  void mesh(int index, const Mat4& m) {
    if (size_t(index) >= g_.meshes.size()) fail("meshes[" + std::to_string(index) + "]", "does not exist");
    const tinygltf::Mesh& gm = g_.meshes[size_t(index)];
    for (size_t p = 0; p < gm.primitives.size(); ++p)
      primitive("meshes[" + std::to_string(index) + "].primitives[" + std::to_string(p) + "]",
                (gm.name.empty() ? "mesh " + std::to_string(index) : gm.name) +
                    (gm.primitives.size() > 1 ? "#" + std::to_string(p) : ""),
                gm.primitives[p], m);
  }

  // The elements of an accessor as doubles (normalised integers scaled to [0, 1]), `width` each.
  std::vector<double> read_accessor(const std::string& where, int index, int type, int width) const {
    if (index < 0 || size_t(index) >= g_.accessors.size())
      fail(where, "accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = g_.accessors[size_t(index)];
    if (a.type != type) fail(where, "accessor " + std::to_string(index) + " has the wrong type");
    if (a.sparse.isSparse) fail(where, "sparse accessors are not supported");
    if (a.bufferView < 0 || size_t(a.bufferView) >= g_.bufferViews.size())
      fail(where, "accessor " + std::to_string(index) + " has no buffer view");
    const tinygltf::BufferView& v = g_.bufferViews[size_t(a.bufferView)];
    if (v.buffer < 0 || size_t(v.buffer) >= g_.buffers.size()) fail(where, "a buffer view names a missing buffer");
    const std::vector<unsigned char>& buf = g_.buffers[size_t(v.buffer)].data;
    const int csize = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
    if (csize <= 0) fail(where, "accessor " + std::to_string(index) + " has an unknown component type");
    const size_t elem = size_t(csize) * size_t(width), stride = v.byteStride ? v.byteStride : elem;
    const size_t begin = v.byteOffset + a.byteOffset;
    const bool fits = v.byteLength <= buf.size() && v.byteOffset <= buf.size() - v.byteLength &&
                      (a.count == 0 || (a.byteOffset <= v.byteLength && elem <= v.byteLength - a.byteOffset &&
                                        a.count - 1 <= (v.byteLength - a.byteOffset - elem) / stride));
    if (!fits) fail(where, "accessor " + std::to_string(index) + " reaches beyond its buffer");
    std::vector<double> out(a.count * size_t(width));
    for (size_t i = 0; i < a.count; ++i)
      for (int k = 0; k < width; ++k) {
        const unsigned char* p = buf.data() + begin + i * stride + size_t(k * csize);
        double x = 0;
        switch (a.componentType) {
          case TINYGLTF_COMPONENT_TYPE_FLOAT: {
            float f;
            std::memcpy(&f, p, 4);
            x = f;
            break;
          }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            x = *p;
            if (a.normalized) x /= 255.0;
            break;
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t u;
            std::memcpy(&u, p, 2);
            x = u;
            if (a.normalized) x /= 65535.0;
            break;
          }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
            uint32_t u;
            std::memcpy(&u, p, 4);
            x = u;
            break;
          }
          default:
            fail(where, "accessor " + std::to_string(index) + ": component type not supported here");
        }
        if (!std::isfinite(x)) fail(where, "accessor " + std::to_string(index) + " holds a non-finite number");
        out[i * size_t(width) + size_t(k)] = x;
      }
    return out;
  }

  void primitive(const std::string& where, const std::string& name, const tinygltf::Primitive& p, const Mat4& m) {
    if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != -1) {
      if (!warned_modes_)
        warned_modes_ = true, res_.warnings.push_back(path_ + ": " + where +
                                                      ": only triangle primitives are read; points, lines, strips "
                                                      "and fans are skipped");
      return;
    }
    const auto pos_it = p.attributes.find("POSITION");
    if (pos_it == p.attributes.end()) fail(where, "has no POSITION");
    const std::vector<double> pos = read_accessor(where, pos_it->second, TINYGLTF_TYPE_VEC3, 3);
    const size_t nv = pos.size() / 3;
    std::vector<double> nrm, uv;
    if (const auto it = p.attributes.find("NORMAL"); it != p.attributes.end()) {
      nrm = read_accessor(where, it->second, TINYGLTF_TYPE_VEC3, 3);
      if (nrm.size() != pos.size()) fail(where, "NORMAL and POSITION differ in count");
    }
    if (const auto it = p.attributes.find("TEXCOORD_0"); it != p.attributes.end()) {
      uv = read_accessor(where, it->second, TINYGLTF_TYPE_VEC2, 2);
      if (uv.size() / 2 != nv) fail(where, "TEXCOORD_0 and POSITION differ in count");
    }
    std::vector<double> idx;
    if (p.indices >= 0) {
      idx = read_accessor(where, p.indices, TINYGLTF_TYPE_SCALAR, 1);
    } else {
      idx.resize(nv);
      for (size_t i = 0; i < nv; ++i) idx[i] = double(i);
    }
    if (idx.size() % 3) fail(where, "its index count is not a multiple of 3");
    for (double i : idx)
      if (!(i < double(nv)))
        fail(where, "index " + std::to_string(uint64_t(i)) + " out of range (" + std::to_string(nv) + " vertices)");
    if (p.material >= 0 && size_t(p.material) >= g_.materials.size()) fail(where, "names a missing material");
    const uint32_t material = p.material >= 0 ? uint32_t(p.material) : default_material();

    // World positions (double), normals by the inverse transpose, texture v flipped to OBJ's.
    const uint32_t base = uint32_t(world_.size() / 3), nbase = uint32_t(s_.normals.size()),
                   tbase = uint32_t(s_.texcoords.size());
    for (size_t i = 0; i < nv; ++i)
      for (int r = 0; r < 3; ++r)
        world_.push_back(m[size_t(r)] * pos[3 * i] + m[size_t(4 + r)] * pos[3 * i + 1] +
                         m[size_t(8 + r)] * pos[3 * i + 2] + m[size_t(12 + r)]);
    const double d = det3(m);
    if (!nrm.empty()) {
      // Cofactor matrix (the inverse transpose up to the determinant's positive scale and sign).
      const double c[9] = {m[5] * m[10] - m[6] * m[9], m[6] * m[8] - m[4] * m[10], m[4] * m[9] - m[5] * m[8],
                           m[9] * m[2] - m[10] * m[1], m[10] * m[0] - m[8] * m[2], m[8] * m[1] - m[9] * m[0],
                           m[1] * m[6] - m[2] * m[5],  m[2] * m[4] - m[0] * m[6],  m[0] * m[5] - m[1] * m[4]};
      const double sign = d < 0 ? -1.0 : 1.0;
      for (size_t i = 0; i < nv; ++i) {
        double n[3];
        for (int r = 0; r < 3; ++r)
          n[r] = sign * (c[r] * nrm[3 * i] + c[3 + r] * nrm[3 * i + 1] + c[6 + r] * nrm[3 * i + 2]);
        const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        s_.normals.push_back(l > 0 ? float3{float(n[0] / l), float(n[1] / l), float(n[2] / l)} : float3{0, 0, 0});
      }
    }
    for (size_t i = 0; i < uv.size() / 2; ++i)
      s_.texcoords.push_back(float2{float(uv[2 * i]), float(1.0 - uv[2 * i + 1])});

    Mesh mesh;
    mesh.name = name;
    mesh.first_tri = uint32_t(s_.triangles.size());
    for (size_t t = 0; t < idx.size(); t += 3) {
      uint32_t v[3] = {uint32_t(idx[t]), uint32_t(idx[t + 1]), uint32_t(idx[t + 2])};
      if (d < 0) std::swap(v[1], v[2]);  // a mirroring transform turns the winding over
      Triangle tri;
      for (int k = 0; k < 3; ++k) {
        tri.v[size_t(k)] = base + v[k];
        tri.n[size_t(k)] = nrm.empty() ? -1 : int32_t(nbase + v[k]);
        tri.t[size_t(k)] = uv.empty() ? -1 : int32_t(tbase + v[k]);
      }
      tri.material = material;
      tri.mesh = uint32_t(s_.meshes.size());
      s_.triangles.push_back(tri);
    }
    mesh.tri_count = uint32_t(s_.triangles.size()) - mesh.first_tri;
    if (mesh.tri_count) s_.meshes.push_back(mesh);
    if (uv.empty() && s_.materials[material].kd_map >= 0) untextured_.insert(material);
  }

  // As for OBJ scenes: the vertices faces use, relative to their bounding box's centre.
  void recentre() {
    std::vector<uint32_t> remap(world_.size() / 3, UINT32_MAX);
    for (const Triangle& t : s_.triangles)
      for (uint32_t v : t.v) remap[v] = 0;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    uint32_t used = 0;
    for (size_t i = 0; i < remap.size(); ++i) {
      if (remap[i] == UINT32_MAX) continue;
      remap[i] = used++;
      for (int c = 0; c < 3; ++c)
        lo[c] = std::min(lo[c], world_[3 * i + size_t(c)]), hi[c] = std::max(hi[c], world_[3 * i + size_t(c)]);
    }
    for (int c = 0; c < 3; ++c) s_.offset[size_t(c)] = 0.5 * (lo[c] + hi[c]);
    s_.positions.resize(used);
    double r2 = 0;
    for (size_t i = 0; i < remap.size(); ++i) {
      if (remap[i] == UINT32_MAX) continue;
      double q[3];
      for (int c = 0; c < 3; ++c) {
        q[c] = world_[3 * i + size_t(c)] - s_.offset[size_t(c)];
        if (!(std::fabs(q[c]) <= kMaxCoordinate))
          throw InputError(
              path_, 0,
              "a vertex lies beyond 1e17 of the centre of the geometry, more than float ray tracing can handle");
      }
      s_.positions[remap[i]] = float3{float(q[0]), float(q[1]), float(q[2])};
      r2 = std::max(r2, q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    }
    for (Triangle& t : s_.triangles)
      for (uint32_t& v : t.v) v = remap[v];
    s_.radius = float(std::sqrt(r2));
    if (!(std::sqrt(r2) >= 1e-18))
      throw InputError(path_, 0, "the faces span less than 1e-18 units: too small for float arithmetic");
    for (uint32_t mat : untextured_) {  // a textured material on a primitive without TEXCOORD_0
      res_.warnings.push_back(path_ + ": material '" + s_.materials[mat].name +
                              "' is textured on a primitive without TEXCOORD_0: there its texture's mean is used");
    }
    if (pending_camera_) {
      try {
        check_camera(s_, *pending_camera_);
        s_.camera = pending_camera_;
      } catch (const std::invalid_argument& e) {
        res_.warnings.push_back(path_ + ": its camera is ignored: " + e.what());
      }
    }
  }

  const std::string& path_;
  const tinygltf::Model& g_;
  LoadResult& res_;
  Scene& s_;
  std::vector<double> world_;  // every primitive's vertices in world coordinates
  int default_material_ = -1;
  bool warned_modes_ = false;
  std::set<uint32_t> untextured_;
  std::optional<Camera> pending_camera_;
};

// The first line of tinygltf's messages, without its trailing newlines.
std::string first_line(std::string s) {
  const size_t nl = s.find('\n');
  if (nl != std::string::npos) s.erase(nl);
  return s.empty() ? "cannot parse" : s;
}

// tinygltf's decoding of a uri (dlib::urldecode: '+' is a space, a bad escape a 0) and its join
// with the folder: the path it will ask the file callbacks for.
std::string tinygltf_request(const std::string& dir, const std::string& uri) {
  const auto hex = [](char c) {
    return c >= '0' && c <= '9'   ? c - '0'
           : c >= 'a' && c <= 'f' ? c - 'a' + 10
           : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                  : 0;
  };
  std::string d;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '+') {
      d += ' ';
    } else if (uri[i] == '%' && uri.size() > i + 2) {
      d += char((hex(uri[i + 1]) << 4) | hex(uri[i + 2]));
      i += 2;
    } else {
      d += uri[i];
    }
  }
  if (dir.empty()) return d;
  return dir.back() == '/' ? dir + d : dir + "/" + d;
}

// The files a glTF names, for tinygltf's file callbacks: each is read at the path decoded as
// RFC 3986 says (not tinygltf's, nor its fall-back to the current folder), within its size, and
// recorded as an input (outputs must not name it).
struct GltfFiles {
  std::map<std::string, const GltfFile*> by_request;  // tinygltf's path -> the file
  std::string dir;
  std::vector<std::string> read;  // the paths opened, decoded
  std::string buffer_error;       // why a buffer could not be read, naming it

  static bool exists(const std::string& request, void* self) {
    return static_cast<GltfFiles*>(self)->by_request.count(request) > 0;
  }
  static std::string expand(const std::string& path, void*) { return path; }
  static bool write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err = "glTF scenes are only read";
    return false;
  }
  static bool read_file(std::vector<unsigned char>* out, std::string* err, const std::string& request, void* self) {
    GltfFiles& f = *static_cast<GltfFiles*>(self);
    const auto it = f.by_request.find(request);
    if (it == f.by_request.end()) {
      *err = "not a file the glTF names";
      return false;
    }
    const GltfFile& file = *it->second;
    const std::string path = (fs::path(f.dir) / file.decoded).string();
    f.read.push_back(path);
    const uint64_t limit = file.buffer ? file.byte_length : kMaxBytes;
    std::string why;
    std::error_code ec;
    std::ifstream in;
    if (fs::is_directory(path, ec)) {
      why = "is a folder, not a file";
    } else {
      in.open(path, std::ios::binary);
      if (!in) why = std::string("cannot open: ") + std::strerror(errno);
    }
    out->clear();
    char buf[1 << 16];
    while (why.empty() && (in.read(buf, sizeof buf) || in.gcount() > 0)) {
      out->insert(out->end(), buf, buf + in.gcount());
      if (out->size() > limit)
        why =
            file.buffer ? "holds more than its byteLength of " + std::to_string(limit) + " bytes" : "larger than 2 GiB";
    }
    if (why.empty() && in.bad()) why = std::string("cannot read: ") + std::strerror(errno);
    if (why.empty() && file.buffer && out->size() != limit)
      why = "holds " + std::to_string(out->size()) + " bytes, not its byteLength of " + std::to_string(limit);
    if (why.empty()) return true;
    why = file.element + ": its file '" + path + "' (uri '" + file.uri + "') " + why;
    if (file.buffer && f.buffer_error.empty()) f.buffer_error = why;
    *err = why;
    out->clear();
    return false;
  }
};

}  // namespace

LoadResult load_gltf(const std::string& path) {
  LoadResult res;
  res.scene.path = path;
  res.inputs.push_back(path);
  const std::string data = read_binary(path);
  if (data.size() > UINT32_MAX) throw InputError(path, 0, "larger than 4 GiB, which glTF cannot address");
  const bool binary = data.size() >= 4 && data.compare(0, 4, "glTF") == 0;
  const std::vector<GltfFile> named = validate_gltf_json(path, gltf_json_text(path, data, binary), binary, kMaxBytes);
  GltfFiles files;
  files.dir = fs::path(path).parent_path().string();
  for (const GltfFile& f : named) {
    const auto [it, added] = files.by_request.emplace(tinygltf_request(files.dir, f.uri), &f);
    if (!added && it->second->decoded != f.decoded)
      throw InputError(path, 0,
                       f.element + ": its uri '" + f.uri + "' and " + it->second->element + "'s '" + it->second->uri +
                           "' name different files that tinygltf cannot tell apart");
  }
  tinygltf::Model g;
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks({&GltfFiles::exists, &GltfFiles::expand, &GltfFiles::read_file, &GltfFiles::write, &files});
  std::string err, warn;
  const bool ok =
      binary ? loader.LoadBinaryFromMemory(&g, &err, &warn, reinterpret_cast<const unsigned char*>(data.data()),
                                           unsigned(data.size()), files.dir)
             : loader.LoadASCIIFromString(&g, &err, &warn, data.data(), unsigned(data.size()), files.dir);
  if (!files.buffer_error.empty()) throw InputError(path, 0, files.buffer_error);
  if (!ok) throw InputError(path, 0, "not a readable glTF 2.0 file: " + first_line(err));
  if (!warn.empty()) res.warnings.push_back(path + ": " + first_line(warn));
  if (!g.lights.empty())
    res.warnings.push_back(path + ": its " + std::to_string(g.lights.size()) + " KHR_lights_punctual light" +
                           (g.lights.size() == 1 ? " is" : "s are") +
                           " left out: light comes from emissive surfaces (emissiveFactor), --sky and --sun");
  for (const std::string& f : files.read)  // every external file read is an input too
    if (std::find(res.inputs.begin(), res.inputs.end(), f) == res.inputs.end()) res.inputs.push_back(f);
  GltfReader(path, g, res).run();
  return res;
}

LoadResult load_scene(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".gltf" || ext == ".glb") return load_gltf(path);
  if (ext == ".ply")
    throw InputError(path, 0, "is a PLY file (a result?): scenes are read from OBJ (.obj) or glTF (.gltf, .glb)");
  return load_obj(path);
}

}  // namespace tpde
