// A small PLY reader, for `tpde-cl render` and the tests: parses the header (format, elements, properties and their
// types) and reads the vertex properties by name, so that tests check files by their structure,
// not by hard-coded byte counts. Reads what write_ply writes: scalar properties and one list
// property per face element, binary little-endian or ASCII. Whatever it would not read right (a
// second vertex element, a property named twice, a list in the vertex element, a face list of
// floats, an unknown header line) is refused with the header line, not guessed at.
#pragma once
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "scene/text_file.h"

namespace tpde {

struct PlyProperty {
  std::string name, type;  // type: float, uchar, int, ...; for a list, the item type
  std::string count_type;  // list length type, or "" for a scalar
};

struct PlyElement {
  std::string name;
  size_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyFile {
  std::string format;  // "binary_little_endian" or "ascii"
  std::vector<std::string> comments;
  std::vector<PlyElement> elements;
  size_t header_bytes = 0, body_bytes = 0;
  std::map<std::string, std::vector<double>> vertex;  // every vertex property, by name
  std::vector<std::vector<int64_t>> faces;            // vertex_indices of each face
  const PlyElement* element(const std::string& name) const;
  bool has_vertex_property(const std::string& name) const { return vertex.count(name) > 0; }
};

// Parses `bytes` (a whole PLY file) as the file `name`; throws InputError(name, header line,
// "not a readable PLY: ...") on anything malformed, including a body longer or shorter than the
// header says.
PlyFile parse_ply(const std::string& bytes, const std::string& name = "PLY data");
// Reads `path` once (a pipe works), within `limits` (the scene files' caps: 2 GiB, 1 MiB a line of
// the header or of an ASCII body); messages say "not a readable <kind>: ...".
PlyFile read_ply(const std::string& path, const std::string& kind = "PLY", const TextLimits& limits = {});

}  // namespace tpde
