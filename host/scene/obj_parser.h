// The OBJ parser: the one reading of an OBJ text's lines, which refuses, naming the line, what
// would make the scene wrong. Numbers must be readable, finite and (for `v` and `vn`) within the
// float range; every face corner v, v/t, v//n or v/t/n must refer to an element defined above it
// (negative indices count back from there); a face needs 3 corners. `v` and `vn` are kept in
// double precision, and faces keep every corner, however many. Faces are grouped as OBJ groups
// them: a group per `g` or `o` line, each face with the material of the `usemtl` before it, from
// the MTL files its `mtllib` lines name (read through MtlReader as the lines come).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <tpde/scene.h>

#include "scene/mtl_reader.h"

namespace tpde {

// One face corner: 0-based indices into the `v`, `vt` and `vn` lists (-1: none given).
struct ObjCorner {
  uint32_t v;
  int32_t vt, vn;
};

// The faces of one `g` or `o` group, in file order.
struct ObjGroup {
  std::string name;                // a `g` line's names joined by spaces, the rest of an `o` line, or ""
  std::vector<uint32_t> sizes;     // corners per face
  std::vector<int32_t> materials;  // per face: an index into MtlReader::materials, or -1 for none
  std::vector<ObjCorner> corners;  // all faces' corners, face after face
};

struct ObjFile {
  std::vector<double> xyz;        // `v` coordinates, in file order
  std::vector<double> nxyz;       // `vn` components, likewise
  std::vector<float2> texcoords;  // `vt` (u, v; v is 0 when left out)
  std::vector<ObjGroup> groups;   // the groups that have faces
  std::optional<Camera> camera;   // a `# tpde-camera` comment
  long camera_line = 0;
};

// Throws InputError naming path:line; warnings (one line each) for `usemtl` names no MTL defines
// and MTL files that cannot be found.
ObjFile parse_obj(const std::string& path, const std::string& text, MtlReader& mtl, std::vector<std::string>& warnings);

// The line of the index-th (0-based) element with keyword `key` ("v", "vn", "f"): for messages
// about an element found wrong after parsing. 0 when there is none.
long line_of_element(const std::string& text, const char* key, uint64_t index);

}  // namespace tpde
