// Points on a scene's surfaces for comparing a result with the reference where users look: random
// points spread by area, and where each lies on a result mesh (the triangle and its barycentric
// weights), so that the result can be interpolated there as a render interpolates it.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include <tpde/sample_mesh.h>
#include <tpde/scene.h>
#include <tpde/solution.h>

#include "trace/embree_scene.h"

namespace tpde {

struct SurfaceSample {
  float3 pos;     // relative to Scene::offset
  float3 normal;  // the face's counter-clockwise unit normal
  uint32_t tri;   // scene triangle
};

// `count` points uniform over the scene's area (emitters and glass included), from `seed`.
std::vector<SurfaceSample> random_surface_points(const Scene& scene, size_t count, uint64_t seed);

// Where points lie on a mesh: the triangle whose plane is parallel to the point's normal (within
// 10 degrees, either orientation) and nearest to it, and the point's barycentric weights there.
class MeshLocator {
 public:
  // The mesh's positions are relative to `offset` (world = pos + offset).
  MeshLocator(const SampleMesh& mesh, const std::array<double, 3>& offset);
  struct Location {
    bool found = false;
    uint32_t tri = 0;
    std::array<float, 3> weight{0.f, 0.f, 0.f};  // of the triangle's corners, summing to 1
    float distance = 0;
  };
  // p in world coordinates minus `offset_of_p`; n the unit normal of its face.
  Location locate(const float3& p, const std::array<double, 3>& offset_of_p, const float3& n) const;

 private:
  const SampleMesh& mesh_;
  std::array<double, 3> offset_;
  Scene shape_;  // the mesh as a scene, for Embree
  std::vector<float3> fn_;
  EmbreeScene rtc_;
};

// A solution's irradiance in `channel` at a located point whose face has unit normal n,
// interpolated from its triangle's corners as a render reads them: each corner gives the side of
// its disc that faces n.
double interpolate_irradiance(const Solution& sol, const MeshLocator::Location& l, const float3& n, int channel = 0);

}  // namespace tpde
