// The loaded scene: triangles grouped into meshes (one per OBJ object/group), diffuse materials
// (Kd reflectance or a map_Kd texture, Ke one-sided emitted radiance, a straight-through
// transmitted fraction for thin glass) and the bounding sphere. Positions are stored relative to
// the scene centre (offset holds it) so that every tolerance can be relative.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "types.h"

namespace tpde {

// A diffuse-reflectance texture (map_Kd) as stored in its file: 8-bit sRGB-encoded texels, row 0
// at the top of the image (texture coordinate v = 1). Reflectance is the linear value.
struct Texture {
  std::string path;  // the file it was read from
  int width = 0, height = 0;
  std::vector<uint8_t> texels;               // width * height * 3, sRGB-encoded
  std::array<float, 3> mean{0.f, 0.f, 0.f};  // linear mean over the texels
  bool grey = true;                          // every texel has R = G = B
};

struct Material {
  std::string name;
  std::array<float, 3> kd{0.f, 0.f, 0.f};        // diffuse reflectance of the opaque part (MTL Kd)
  std::array<float, 3> ke{0.f, 0.f, 0.f};        // emitted radiance, W/(m^2 sr) per channel
  std::array<float, 3> transmit{0.f, 0.f, 0.f};  // fraction passing straight through (thin glass)
  int32_t kd_map = -1;                           // index into Scene::textures (replaces Kd), or -1
  bool emits() const { return ke[0] > 0.f || ke[1] > 0.f || ke[2] > 0.f; }
  bool transmits() const { return transmit[0] > 0.f || transmit[1] > 0.f || transmit[2] > 0.f; }
  // The reflectance where no texture applies: (1 - transmit) Kd.
  std::array<float, 3> reflectance() const {
    return {(1.f - transmit[0]) * kd[0], (1.f - transmit[1]) * kd[1], (1.f - transmit[2]) * kd[2]};
  }
};

struct Triangle {
  std::array<uint32_t, 3> v;             // indices into Scene::positions
  std::array<int32_t, 3> n;              // indices into Scene::normals, or -1 when the OBJ gave none
  std::array<int32_t, 3> t{-1, -1, -1};  // indices into Scene::texcoords, or -1
  uint32_t material;
  uint32_t mesh;
};

struct Mesh {
  std::string name;
  uint32_t first_tri = 0;  // triangles of a mesh are contiguous in Scene::triangles
  uint32_t tri_count = 0;
};

// A pinhole camera in world coordinates (as in the scene file).
struct Camera {
  float3 eye, target, up;
  float fov_degrees;  // vertical
};

struct Scene {
  std::string path;
  std::vector<float3> positions;  // relative to `offset`
  std::vector<float3> normals;    // from vn
  std::vector<float2> texcoords;  // from vt (u, v; v = 0 at the bottom of an image)
  std::vector<Texture> textures;  // the map_Kd images the materials use
  std::vector<Triangle> triangles;
  std::vector<Material> materials;
  std::vector<Mesh> meshes;
  std::array<double, 3> offset{0, 0, 0};  // world position = positions[i] + offset
  float radius = 0.f;                     // bounding-sphere radius around the origin
  std::optional<Camera> camera;           // the file's `# tpde-camera` comment, if any

  float3 face_normal(uint32_t tri) const;    // unit, counter-clockwise
  std::vector<float3> face_normals() const;  // of every triangle
  float area(uint32_t tri) const;
  size_t emitter_count() const;
  // Whether some triangle's material reflects (a Kd above 0 where it is opaque, or a texture).
  bool reflects() const;
  // Makes material `name` emit radiance ke (W/(m^2 sr) per channel), as an MTL Ke would. Throws
  // OptionError("emit", ...) naming the scene's materials when there is no such material, or when
  // ke is negative or not finite.
  void set_emission(const std::string& name, const std::array<float, 3>& ke);
};

// Luminance weights (Rec. 709) used for emitter selection and survival probabilities.
inline float luminance(const std::array<float, 3>& c) { return 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2]; }
// The same in double precision (irradiance and radiosity values).
inline double luminance(const std::array<double, 3>& c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

}  // namespace tpde
