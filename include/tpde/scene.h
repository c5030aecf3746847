// The loaded scene: triangles grouped into meshes (one per OBJ object/group), diffuse materials
// (Kd reflectance, Ke one-sided emitted radiance) and the bounding sphere. Positions are stored
// relative to the scene centre (offset holds it) so that every tolerance can be relative.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "types.h"

namespace tpde {

struct Material {
  std::string name;
  std::array<float, 3> kd{0.f, 0.f, 0.f};  // diffuse reflectance
  std::array<float, 3> ke{0.f, 0.f, 0.f};  // emitted radiance, W/(m^2 sr) per channel
  bool emits() const { return ke[0] > 0.f || ke[1] > 0.f || ke[2] > 0.f; }
};

struct Triangle {
  std::array<uint32_t, 3> v;   // indices into Scene::positions
  std::array<int32_t, 3> n;    // indices into Scene::normals, or -1 when the OBJ gave none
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
  std::vector<Triangle> triangles;
  std::vector<Material> materials;
  std::vector<Mesh> meshes;
  std::array<double, 3> offset{0, 0, 0};  // world position = positions[i] + offset
  float radius = 0.f;                     // bounding-sphere radius around the origin
  std::optional<Camera> camera;           // the file's `# tpde-camera` comment, if any

  float3 face_normal(uint32_t tri) const;  // unit, counter-clockwise
  std::vector<float3> face_normals() const;  // of every triangle
  float area(uint32_t tri) const;
  size_t emitter_count() const;
};

// Luminance weights (Rec. 709) used for emitter selection and survival probabilities.
inline float luminance(const std::array<float, 3>& c) {
  return 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2];
}

}  // namespace tpde
