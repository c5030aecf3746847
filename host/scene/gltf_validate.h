// The glTF JSON checked before tinygltf reads it: tinygltf recurses without a limit, truncates
// indices to int, drops what it cannot convert and ignores required extensions, so whatever it
// would misread is refused here as an InputError naming the file and the element
// ("meshes[0].primitives[0]: no attributes").
#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace tpde {

// JSON nested deeper than this is refused before it is parsed (tinygltf converts `extras` by
// recursion, and 20,000 levels overflow the stack); glTF itself needs fewer than 10.
constexpr int kMaxGltfJsonDepth = 256;

// The JSON text of a glTF file: all of a .gltf, or the JSON chunk of a .glb (its header checked).
std::string_view gltf_json_text(const std::string& path, const std::string& data, bool binary);

// A file outside the glTF that it names: a buffer or an image with a uri that is not a data: URI.
struct GltfFile {
  std::string element;   // "buffers[0]", "images[2]"
  std::string uri;       // as written
  std::string decoded;   // the uri percent-decoded (RFC 3986): the file name relative to the glTF
  bool buffer;           // a buffer (must be read) rather than an image (a warning when unreadable)
  uint64_t byte_length;  // a buffer's byteLength, the size its file must have
};

// Checks the JSON of the glTF at `path` (nesting depth, asset.version, extensionsRequired, every
// index, count, offset, stride, enumeration and fixed-length array the glTF 2.0 schema defines for
// the objects this loader reads, and that the nodes form disjoint trees); returns its external
// files. `binary`: a .glb, whose first buffer may be its BIN chunk.
std::vector<GltfFile> validate_gltf_json(const std::string& path, std::string_view json, bool binary,
                                         uint64_t max_buffer_bytes);

}  // namespace tpde
