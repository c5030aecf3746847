// The MTL files of an OBJ, read as its `mtllib` lines name them: each once (text_file.h), relative
// to the OBJ's folder, pre-scanned, then parsed by tinyobjloader's LoadMtl. The pre-scan refuses, naming the MTL
// line, what tinyobjloader would read as 0 or as an infinity (`Ke 1 nan 1`, `Kd inf`,
// `Kd spectral f.rfl`), reflectances outside [0, 1] and radiances the float outputs cannot hold;
// it expands the one-number form `Kd 0.5` to `Kd 0.5 0.5 0.5` as the MTL format defines it
// (tinyobjloader would read 0.5 0 0).
#pragma once
#include <tiny_obj_loader.h>

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace tpde {

// Largest emitted radiance accepted: the emitter's radiosity pi Ke must fit a float.
constexpr double kMaxRadiance = 1e38;

// The checked text of one MTL file, to hand to tinyobjloader; `defined_at` gets the line of every
// `newmtl`. Throws InputError naming file:line.
std::string prescan_mtl(const std::string& file, const std::string& text,
                        std::map<std::string, std::pair<std::string, long>>& defined_at);

class MtlReader {
 public:
  explicit MtlReader(std::filesystem::path dir) : dir_(std::move(dir)) {}
  // Adds the materials of the MTL file `name`; false, reading nothing, when there is no such file.
  // A material defined again keeps its first definition's index (as in LoadMtl).
  bool load(const std::string& name);
  // The index in `materials` of the material named, or -1 when no file read so far defines it.
  int32_t find(const std::string& material) const;

  std::vector<tinyobj::material_t> materials;                      // in the order defined
  std::map<std::string, std::pair<std::string, long>> defined_at;  // material -> (MTL file, line)
  std::vector<std::string> read;                                   // MTL files read, in order
  std::string warnings;                                            // LoadMtl's, a line each

 private:
  std::filesystem::path dir_;
  std::map<std::string, int> index_;
};

}  // namespace tpde
