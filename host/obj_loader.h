// Loads a Wavefront OBJ scene and its MTL materials (through tinyobjloader) into a Scene.
// Throws InputError naming the file and line for anything that would make the result wrong.
#pragma once
#include <string>
#include <vector>

#include "scene.h"

namespace tpde {

struct LoadResult {
  Scene scene;
  std::vector<std::string> warnings;  // each one line, for the user
};

LoadResult load_obj(const std::string& path);

}  // namespace tpde
