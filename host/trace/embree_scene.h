// An Embree device and scene holding every triangle of a Scene as one geometry (primitive id =
// scene triangle index), released with the object: for the tools that need plain nearest-hit
// queries (the reference path tracer, the direct-light rays) rather than the photon tracer's
// two-hit traversal.
#pragma once
#include <embree3/rtcore.h>

#include <vector>

#include <tpde/sample_mesh.h>
#include <tpde/scene.h>

namespace tpde {

// A sample mesh's triangles as a scene (one mesh, material 0, no normals), for an EmbreeScene of
// the mesh itself: point queries and nearest hits on its triangles.
Scene mesh_as_scene(const SampleMesh& m);

class EmbreeScene {
 public:
  // Throws std::runtime_error when Embree cannot build it.
  explicit EmbreeScene(const Scene& scene);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;
  RTCScene get() const { return scene_; }
  // Appends the scene triangles whose bounding box lies within `radius` of p and whose plane
  // passes within it (a superset of those within radius, cheap to test).
  void faces_near(const Scene& s, float3 p, float radius, std::vector<uint32_t>& out) const;

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::vector<float> vertices_;    // padded: Embree reads 16 bytes past the last vertex
  std::vector<uint32_t> indices_;
  std::vector<float3> face_n_;
};

}  // namespace tpde
