// Loading a scene: a Wavefront OBJ (the project's own parser) and its MTL materials (through
// tinyobjloader), or a glTF 2.0 file (through tinygltf), into a Scene.
// Anything that would make the result wrong throws InputError, naming the file and line. Each file
// is read once, so named pipes and process substitutions work; the scene keeps the vertices its
// faces use, relative to their centre.
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "scene.h"

namespace tpde {

// A bad scene file: the message reads "file:line: what" (the line is left out when unknown).
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, long line, const std::string& what);
  const std::string& file() const { return file_; }
  long line() const { return line_; }

 private:
  std::string file_;
  long line_;
};

struct LoadResult {
  Scene scene;
  std::vector<std::string> warnings;  // each one line, for the user
  std::vector<std::string>
      inputs;  // the files read: the scene, its MTLs and textures, glTF buffers and images (outputs must not name them)
};

LoadResult load_obj(const std::string& path);
// A glTF 2.0 scene (.gltf, or binary .glb): the default scene's nodes with their transforms, one
// mesh per triangle primitive; baseColorFactor (times baseColorTexture) is Kd, emissiveFactor
// times KHR_materials_emissive_strength is Ke; its first perspective camera the default view.
LoadResult load_gltf(const std::string& path);
// By extension: .gltf and .glb through load_gltf, a .ply refused (a result, not a scene), anything
// else through load_obj.
LoadResult load_scene(const std::string& path);

// A scene held in arrays (a pipeline's own mesh): world positions, x y z per vertex; triangles,
// three vertex indices each, counter-clockwise seen from the front; a material per triangle
// (material_of, index into materials; empty: all the first); optionally a mesh per triangle
// (mesh_of, named by mesh_names) and a normal per vertex (x y z; empty: the crease rule).
struct ArrayScene {
  std::vector<double> positions;
  std::vector<uint32_t> triangles;
  std::vector<Material> materials;
  std::vector<uint32_t> material_of, mesh_of;
  std::vector<std::string> mesh_names;
  std::vector<double> normals;
};
// Checks the arrays as the loaders check a file (indices in range, coordinates finite and within
// 1e17 of the centre, Kd in [0, 1], Ke 0 or a float's normal range), throwing InputError named
// `name`; the scene keeps the vertices its faces use, relative to their centre.
LoadResult make_scene(const std::string& name, const ArrayScene& arrays);

}  // namespace tpde
