// The project's one owner of an Embree device and scene, released with the object however its
// user ends (a throw included): triangles over a vertex array as one geometry or as parts (the
// photon tracer's one geometry per mesh, with its two-hit filter). Built from a Scene (primitive
// id = scene triangle index; point queries by faces_near), from a sample mesh (the renderer), or
// from arrays.
#pragma once
#include <embree3/rtcore.h>

#include <vector>

#include <tpde/sample_mesh.h>
#include <tpde/scene.h>

namespace tpde {

// A sample mesh's triangles as a scene (one mesh, material 0, no normals), for an EmbreeScene of
// the mesh itself: point queries and nearest hits on its triangles.
Scene mesh_as_scene(const SampleMesh& m);

// A scene's triangles as EmbreeScene takes them: three vertex ids each, in scene order.
std::vector<uint32_t> triangle_indices(const Scene& scene);

class EmbreeScene {
 public:
  // A run of triangles that becomes one geometry, attached with its index in `parts` as its id.
  struct Part {
    size_t first_tri = 0, count = 0;
  };
  // `indices`: three vertex ids a triangle; each part's triangles get `filter` as their intersect
  // filter (nullptr: none). Throws std::runtime_error when Embree cannot build it.
  EmbreeScene(const std::vector<float3>& positions, std::vector<uint32_t> indices, const std::vector<Part>& parts,
              RTCFilterFunctionN filter = nullptr);
  explicit EmbreeScene(const Scene& scene);   // one geometry; faces_near works
  explicit EmbreeScene(const SampleMesh& m);  // one geometry
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;
  RTCScene get() const { return scene_; }
  RTCDevice device() const { return device_; }
  // Appends the scene triangles whose bounding box lies within `radius` of p and whose plane
  // passes within it (a superset of those within radius, cheap to test); built from that Scene.
  void faces_near(const Scene& s, float3 p, float radius, std::vector<uint32_t>& out) const;

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::vector<float> vertices_;  // padded: Embree reads 16 bytes past the last vertex
  std::vector<uint32_t> indices_;
  std::vector<float3> face_n_;  // of a Scene's triangles, for faces_near
};

}  // namespace tpde
