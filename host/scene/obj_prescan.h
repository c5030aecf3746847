// The pre-scan of an OBJ text: what tinyobjloader would read silently but wrongly, found first so
// that the message can name the line. It refuses numbers that are not finite or do not fit a float
// (`v 1e39`, `vn nan`), face corners that are malformed or out of range, and faces of fewer than 3
// corners; it keeps `v` and `vn` in double precision and the true corner count of every polygon
// of 256 corners or more (tinyobjloader stores a face's corner count in an unsigned char).
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <tpde/scene.h>

namespace tpde {

struct ObjPrescan {
  std::vector<double> xyz;                 // `v` coordinates, double precision, in file order
  std::vector<double> nxyz;                // `vn` components, likewise
  uint64_t faces = 0;                      // `f` lines
  std::map<uint64_t, uint32_t> big_faces;  // face index (file order) -> corners, for >= 256 corners
  std::map<std::string, long> mtllibs;     // each MTL file named, with its first line
  std::optional<Camera> camera;            // a `# tpde-camera` comment
  long camera_line = 0;
};

ObjPrescan prescan_obj(const std::string& path, const std::string& text);

// The line of the index-th (0-based) element with keyword `key` ("v", "vn", "f"): for messages
// about an element found wrong after parsing. 0 when there is none.
long line_of_element(const std::string& text, const char* key, uint64_t index);

}  // namespace tpde
