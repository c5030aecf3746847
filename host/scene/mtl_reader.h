// The MTL files of an OBJ, for tinyobjloader: each read once (text_file.h), relative to the OBJ's
// folder, and pre-scanned before tinyobjloader parses it. The pre-scan refuses, naming the MTL
// line, what tinyobjloader would read as 0 or as an infinity (`Ke 1 nan 1`, `Kd inf`,
// `Kd spectral f.rfl`), reflectances outside [0, 1] and radiances the float outputs cannot hold;
// it expands the one-number form `Kd 0.5` to `Kd 0.5 0.5 0.5` as the MTL format defines it
// (tinyobjloader would read 0.5 0 0).
#pragma once
#include <tiny_obj_loader.h>

#include <filesystem>
#include <map>
#include <set>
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

class MtlReader final : public tinyobj::MaterialReader {
 public:
  explicit MtlReader(std::filesystem::path dir) : dir_(std::move(dir)) {}
  bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* index, std::string* warn, std::string* err) override;

  std::map<std::string, std::pair<std::string, long>> defined_at;  // material -> (MTL file, line)
  std::set<std::string> missing;                                   // mtllib names not found
  std::vector<std::string> read;                                   // MTL files read, in order

 private:
  std::filesystem::path dir_;
};

}  // namespace tpde
