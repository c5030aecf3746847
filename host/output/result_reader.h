// read_result with the files it read, for tpde-cl's output path checks: the result, then every
// buffer and image file a glTF result names (as tinygltf found them, percent-decoded).
#pragma once
#include <string>
#include <vector>

#include <tpde/output.h>

namespace tpde {

SavedResult read_result(const std::string& path, std::vector<std::string>& inputs);

}  // namespace tpde
