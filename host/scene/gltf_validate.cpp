// The glTF 2.0 schema's rules for what this loader and tinygltf read, checked on the JSON text (its
// nesting depth) and then on the document parsed by nlohmann json, where every value is still as
// written: tinygltf would truncate 2^31 to int, drop 0.5 where it wants an integer and ignore a
// negative offset.
#include "scene/gltf_validate.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <optional>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include <tpde/load.h>

namespace tpde {
namespace {

using json = nlohmann::json;

// The extensions this loader reads (gltf_loader.cpp); a file requiring any other is refused.
// KHR_lights_punctual only adds point, spot and directional lights (Blender's exports require it
// when they hold any): the loader reads the rest of the file as it is and says the lights are
// left out, as a radiosity of emitting surfaces has no place for them.
const std::set<std::string> kSupportedExtensions = {"KHR_materials_emissive_strength", "KHR_lights_punctual"};

// Refuses [ and { nested beyond kMaxGltfJsonDepth outside strings, before any parser recurses.
void check_depth(const std::string& path, std::string_view text, bool binary) {
  int depth = 0;
  long line = 1;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (in_string) {
      if (c == '\\')
        ++i;  // an escaped quote does not end the string
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxGltfJsonDepth)
        throw InputError(path, binary ? 0 : line,
                         std::string(binary ? "its JSON chunk" : "its JSON") +
                             " nests arrays and objects deeper than " + std::to_string(kMaxGltfJsonDepth) + " levels");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

int hex(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// RFC 3986 percent-decoding ('+' stays '+'); nullopt for a malformed escape or a decoded NUL.
std::optional<std::string> percent_decode(const std::string& uri) {
  std::string out;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] != '%') {
      out += uri[i];
      continue;
    }
    if (i + 2 >= uri.size()) return std::nullopt;
    const int hi = hex(uri[i + 1]), lo = hex(uri[i + 2]);
    if (hi < 0 || lo < 0 || (hi == 0 && lo == 0)) return std::nullopt;
    out += char(hi * 16 + lo);
    i += 2;
  }
  return out;
}

// A value as written, shortened for a message.
std::string shown(const json& v) {
  std::string s = v.dump();
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

class Validator {
 public:
  Validator(const std::string& path, const json& doc, bool binary, uint64_t max_bytes)
      : path_(path), doc_(doc), binary_(binary), max_bytes_(max_bytes) {}

  std::vector<GltfFile> run() {
    if (!doc_.is_object()) throw InputError(path_, 0, "not a readable glTF 2.0 file: its JSON is not an object");
    asset();
    extensions();
    static const char* const kCollections[] = {"accessors", "animations", "buffers", "bufferViews", "cameras",
                                               "images",    "materials",  "meshes",  "nodes",       "samplers",
                                               "scenes",    "skins",      "textures"};
    for (const char* key : kCollections) {
      const json* a = member(doc_, key);
      if (!a) continue;
      if (!a->is_array()) fail(key, "must be an array, not " + shown(*a));
      for (size_t i = 0; i < a->size(); ++i)
        if (!(*a)[i].is_object()) fail(at(key, i), "must be an object, not " + shown((*a)[i]));
    }
    id(doc_, "scene", "", "scenes");
    each("scenes", [&](const json& o, const std::string& w) { ids(o, "nodes", w, "nodes"); });
    each("nodes", [&](const json& o, const std::string& w) { node(o, w); });
    each("meshes", [&](const json& o, const std::string& w) { mesh(o, w); });
    each("accessors", [&](const json& o, const std::string& w) { accessor(o, w); });
    each("bufferViews", [&](const json& o, const std::string& w) {
      id(o, "buffer", w, "buffers", true);
      integer(o, "byteOffset", w, 0, max_bytes_);
      integer(o, "byteLength", w, 1, max_bytes_, true);
      if (const auto s = integer(o, "byteStride", w, 4, 252); s && *s % 4)
        fail(w + ".byteStride", "must be a multiple of 4");
      one_of(o, "target", w, {34962, 34963});
    });
    each("buffers", [&](const json& o, const std::string& w) { buffer(o, w); });
    each("images", [&](const json& o, const std::string& w) { image(o, w); });
    each("textures", [&](const json& o, const std::string& w) {
      id(o, "sampler", w, "samplers");
      id(o, "source", w, "images");
    });
    each("samplers", [&](const json& o, const std::string& w) {
      one_of(o, "magFilter", w, {9728, 9729});
      one_of(o, "minFilter", w, {9728, 9729, 9984, 9985, 9986, 9987});
      one_of(o, "wrapS", w, {33071, 33648, 10497});
      one_of(o, "wrapT", w, {33071, 33648, 10497});
    });
    each("materials", [&](const json& o, const std::string& w) { material(o, w); });
    each("cameras", [&](const json& o, const std::string& w) { camera(o, w); });
    each("skins", [&](const json& o, const std::string& w) {
      id(o, "inverseBindMatrices", w, "accessors");
      id(o, "skeleton", w, "nodes");
      if (!member(o, "joints")) fail(w, "has no joints");
      ids(o, "joints", w, "nodes", 1);
    });
    each("animations", [&](const json& o, const std::string& w) { animation(o, w); });
    trees();
    return std::move(files_);
  }

 private:
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw InputError(path_, 0, where.empty() ? what : where + ": " + what);
  }
  static std::string at(const std::string& array, size_t i) { return array + "[" + std::to_string(i) + "]"; }
  static std::string dot(const std::string& where, const char* key) { return where.empty() ? key : where + "." + key; }
  static const json* member(const json& o, const char* key) {
    const auto it = o.find(key);
    return it == o.end() ? nullptr : &*it;
  }
  size_t count(const char* collection) const {
    const json* a = member(doc_, collection);
    return a ? a->size() : 0;
  }
  template <class F>
  void each(const char* collection, F check) {
    if (const json* a = member(doc_, collection))
      for (size_t i = 0; i < a->size(); ++i) check((*a)[i], at(collection, i));
  }

  // An object member (nullptr when absent and not required).
  const json* object(const json& o, const char* key, const std::string& where, bool required = false) const {
    const json* v = member(o, key);
    if (!v) {
      if (required) fail(where, std::string("has no ") + key);
      return nullptr;
    }
    if (!v->is_object()) fail(dot(where, key), "must be an object, not " + shown(*v));
    return v;
  }

  uint64_t integer_value(const json& v, const std::string& where, uint64_t lo, uint64_t hi) const {
    if (!v.is_number_integer()) fail(where, "must be an integer, not " + shown(v));
    if (v.is_number_unsigned() && v.get<uint64_t>() >= lo && v.get<uint64_t>() <= hi) return v.get<uint64_t>();
    fail(where, shown(v) + " is out of range (" + std::to_string(lo) + " to " + std::to_string(hi) + ")");
  }
  std::optional<uint64_t> integer(const json& o, const char* key, const std::string& where, uint64_t lo, uint64_t hi,
                                  bool required = false) const {
    const json* v = member(o, key);
    if (!v) {
      if (required) fail(where, std::string("has no ") + key);
      return std::nullopt;
    }
    return integer_value(*v, dot(where, key), lo, hi);
  }
  void one_of(const json& o, const char* key, const std::string& where, std::initializer_list<uint64_t> allowed,
              bool required = false) const {
    const json* v = member(o, key);
    if (!v) {
      if (required) fail(where, std::string("has no ") + key);
      return;
    }
    if (v->is_number_unsigned() && std::find(allowed.begin(), allowed.end(), v->get<uint64_t>()) != allowed.end())
      return;
    std::string list;
    for (uint64_t a : allowed) list += (list.empty() ? "" : ", ") + std::to_string(a);
    fail(dot(where, key), shown(*v) + " is not one of " + list);
  }
  std::string string(const json& o, const char* key, const std::string& where,
                     std::initializer_list<const char*> allowed, bool required = false) const {
    const json* v = member(o, key);
    if (!v) {
      if (required) fail(where, std::string("has no ") + key);
      return "";
    }
    if (!v->is_string()) fail(dot(where, key), "must be a string, not " + shown(*v));
    const std::string s = v->get<std::string>();
    if (allowed.size() == 0) return s;
    std::string list;
    for (const char* a : allowed) {
      if (s == a) return s;
      list += std::string(list.empty() ? "" : ", ") + a;
    }
    fail(dot(where, key), shown(*v) + " is not one of " + list);
  }
  void boolean(const json& o, const char* key, const std::string& where) const {
    if (const json* v = member(o, key); v && !v->is_boolean())
      fail(dot(where, key), "must be true or false, not " + shown(*v));
  }
  double number_value(const json& v, const std::string& where, double lo, double hi) const {
    if (!v.is_number()) fail(where, "must be a number, not " + shown(v));
    const double x = v.get<double>();
    if (!(x >= lo && x <= hi)) {
      std::ostringstream range;
      if (hi == HUGE_VAL)
        range << "must be at least " << lo;
      else
        range << "must lie in [" << lo << ", " << hi << "]";
      fail(where, shown(v) + " is out of range: it " + range.str());
    }
    return x;
  }
  void number(const json& o, const char* key, const std::string& where, double lo, double hi,
              bool required = false) const {
    const json* v = member(o, key);
    if (!v) {
      if (required) fail(where, std::string("has no ") + key);
      return;
    }
    number_value(*v, dot(where, key), lo, hi);
  }
  // An array of numbers: exactly n of them (0: any number), each in [lo, hi].
  void numbers(const json& o, const char* key, const std::string& where, size_t n, double lo, double hi) const {
    const json* v = member(o, key);
    if (!v) return;
    const std::string w = dot(where, key);
    if (!v->is_array()) fail(w, "must be an array of numbers, not " + shown(*v));
    if (n && v->size() != n) fail(w, "must hold " + std::to_string(n) + " numbers, not " + std::to_string(v->size()));
    for (size_t i = 0; i < v->size(); ++i) number_value((*v)[i], at(w, i), lo, hi);
  }

  // An index into the root's array `collection`.
  void id_value(const json& v, const std::string& where, const char* collection) const {
    if (!v.is_number_integer()) fail(where, "must be an index of " + std::string(collection) + ", not " + shown(v));
    const size_t n = count(collection);
    if (!v.is_number_unsigned() || v.get<uint64_t>() >= n)
      fail(where, shown(v) + " is not an index of " + collection + " (" + std::to_string(n) + " defined)");
  }
  void id(const json& o, const char* key, const std::string& where, const char* collection,
          bool required = false) const {
    const json* v = member(o, key);
    if (!v) {
      if (required) fail(where, std::string("has no ") + key);
      return;
    }
    id_value(*v, dot(where, key), collection);
  }
  // An array of indices, at least `min` of them, none twice.
  void ids(const json& o, const char* key, const std::string& where, const char* collection, size_t min = 0) const {
    const json* v = member(o, key);
    if (!v) return;
    const std::string w = dot(where, key);
    if (!v->is_array()) fail(w, "must be an array of indices of " + std::string(collection) + ", not " + shown(*v));
    if (v->size() < min) fail(w, "must not be empty");
    std::set<uint64_t> seen;
    for (size_t i = 0; i < v->size(); ++i) {
      id_value((*v)[i], at(w, i), collection);
      if (!seen.insert((*v)[i].get<uint64_t>()).second) fail(at(w, i), shown((*v)[i]) + " is listed twice");
    }
  }

  // ---- the root --------------------------------------------------------------------------

  static bool version_2x(const std::string& s, bool minor_zero) {
    if (s.size() < 3 || s.compare(0, 2, "2.") != 0) return false;
    for (size_t i = 2; i < s.size(); ++i)
      if (s[i] < '0' || s[i] > '9') return false;
    return !minor_zero || s.find_first_not_of('0', 2) == std::string::npos;
  }

  void asset() const {
    const json* a = object(doc_, "asset", "", true);
    const std::string version = string(*a, "version", "asset", {}, true);
    if (!version_2x(version, false)) fail("asset.version", "'" + version + "' is not glTF 2.0 (2.x)");
    if (member(*a, "minVersion")) {
      const std::string min = string(*a, "minVersion", "asset", {});
      if (!version_2x(min, true)) fail("asset.minVersion", "'" + min + "': this loader reads glTF 2.0");
    }
  }

  void extensions() const {
    for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
      const json* v = member(doc_, key);
      if (!v) continue;
      if (!v->is_array()) fail(key, "must be an array of names, not " + shown(*v));
      for (size_t i = 0; i < v->size(); ++i)
        if (!(*v)[i].is_string()) fail(at(key, i), "must be a name, not " + shown((*v)[i]));
    }
    std::string unsupported;
    if (const json* v = member(doc_, "extensionsRequired"))
      for (const json& e : *v)
        if (!kSupportedExtensions.count(e.get<std::string>()))
          unsupported += (unsupported.empty() ? "" : ", ") + e.get<std::string>();
    if (!unsupported.empty()) {
      std::string supported;
      for (const std::string& s : kSupportedExtensions) supported += (supported.empty() ? "" : ", ") + s;
      fail("extensionsRequired",
           "the file needs " + unsupported + ", which this loader does not read (it reads " + supported + ")");
    }
  }

  // ---- objects ---------------------------------------------------------------------------

  void node(const json& o, const std::string& w) const {
    id(o, "camera", w, "cameras");
    id(o, "skin", w, "skins");
    id(o, "mesh", w, "meshes");
    ids(o, "children", w, "nodes");
    numbers(o, "matrix", w, 16, -HUGE_VAL, HUGE_VAL);
    numbers(o, "rotation", w, 4, -1, 1);
    numbers(o, "scale", w, 3, -HUGE_VAL, HUGE_VAL);
    numbers(o, "translation", w, 3, -HUGE_VAL, HUGE_VAL);
    numbers(o, "weights", w, 0, -HUGE_VAL, HUGE_VAL);
    if (member(o, "matrix") && (member(o, "translation") || member(o, "rotation") || member(o, "scale")))
      fail(w, "has both a matrix and translation, rotation or scale");
    if (const json* m = member(o, "matrix"))
      if ((*m)[3] != 0.0 || (*m)[7] != 0.0 || (*m)[11] != 0.0 || (*m)[15] != 1.0)
        fail(w + ".matrix", "its last row must be 0 0 0 1 (glTF transforms are affine)");
    if (const json* r = member(o, "rotation")) {
      double len2 = 0;
      for (const json& x : *r) len2 += x.get<double>() * x.get<double>();
      if (!(std::fabs(std::sqrt(len2) - 1) <= 1e-3))
        fail(w + ".rotation", "must be a unit quaternion (its length is within 1e-3 of 1)");
    }
  }

  void mesh(const json& o, const std::string& w) const {
    const json* p = member(o, "primitives");
    if (!p) fail(w, "has no primitives");
    if (!p->is_array() || p->empty())
      fail(w + ".primitives", "must be an array of at least one primitive, not " + shown(*p));
    for (size_t i = 0; i < p->size(); ++i) {
      const json& q = (*p)[i];
      const std::string pw = at(w + ".primitives", i);
      if (!q.is_object()) fail(pw, "must be an object, not " + shown(q));
      const json* a = object(q, "attributes", pw);
      if (!a || a->empty()) fail(pw, "no attributes");
      for (const auto& [name, v] : a->items()) id_value(v, pw + ".attributes." + name, "accessors");
      id(q, "indices", pw, "accessors");
      if (const json* i = member(q, "indices")) {  // unsigned integers, as they are (a float would be truncated)
        const json& a = (*member(doc_, "accessors"))[i->get<size_t>()];
        const json* c = member(a, "componentType");
        const json* norm = member(a, "normalized");
        if (!c || !(*c == 5121 || *c == 5123 || *c == 5125) || (norm && *norm == true))
          fail(pw + ".indices", "accessor " + shown(*i) + " must hold unsigned bytes, shorts or ints, not normalized");
      }
      id(q, "material", pw, "materials");
      integer(q, "mode", pw, 0, 6);
      if (const json* t = member(q, "targets")) {
        if (!t->is_array()) fail(pw + ".targets", "must be an array, not " + shown(*t));
        for (size_t k = 0; k < t->size(); ++k) {
          const std::string tw = at(pw + ".targets", k);
          if (!(*t)[k].is_object()) fail(tw, "must be an object, not " + shown((*t)[k]));
          for (const auto& [name, v] : (*t)[k].items()) id_value(v, tw + "." + name, "accessors");
        }
      }
    }
    numbers(o, "weights", w, 0, -HUGE_VAL, HUGE_VAL);
  }

  void accessor(const json& o, const std::string& w) const {
    id(o, "bufferView", w, "bufferViews");
    integer(o, "byteOffset", w, 0, max_bytes_);
    one_of(o, "componentType", w, {5120, 5121, 5122, 5123, 5125, 5126}, true);
    boolean(o, "normalized", w);
    if (const json* norm = member(o, "normalized");
        norm && *norm == true && (o.at("componentType") == 5125 || o.at("componentType") == 5126))
      fail(w + ".normalized", "must not be true for unsigned ints or floats");
    integer(o, "count", w, 1, max_bytes_, true);
    const std::string type = string(o, "type", w, {"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"}, true);
    const size_t n = type == "SCALAR" ? 1
                     : type == "MAT2" ? 4
                     : type == "MAT3" ? 9
                     : type == "MAT4" ? 16
                                      : size_t(type[3] - '0');
    numbers(o, "min", w, n, -HUGE_VAL, HUGE_VAL);
    numbers(o, "max", w, n, -HUGE_VAL, HUGE_VAL);
    if (const json* s = object(o, "sparse", w)) {
      const std::string sw = w + ".sparse";
      integer(*s, "count", sw, 1, max_bytes_, true);
      const json* i = object(*s, "indices", sw, true);
      id(*i, "bufferView", sw + ".indices", "bufferViews", true);
      integer(*i, "byteOffset", sw + ".indices", 0, max_bytes_);
      one_of(*i, "componentType", sw + ".indices", {5121, 5123, 5125}, true);
      const json* v = object(*s, "values", sw, true);
      id(*v, "bufferView", sw + ".values", "bufferViews", true);
      integer(*v, "byteOffset", sw + ".values", 0, max_bytes_);
    }
  }

  // A uri naming a file: percent-decoded, relative (no scheme, no leading '/'); data: URIs are
  // tinygltf's to decode.
  void uri(const json& o, const std::string& w, bool buffer) {
    const std::string u = string(o, "uri", w, {});
    if (u.rfind("data:", 0) == 0) return;
    const size_t colon = u.find(':');
    if (u.empty()) fail(w + ".uri", "is empty");
    if (colon != std::string::npos && colon > 0 && std::isalpha((unsigned char)u[0]) &&
        u.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789+-.") >= colon)
      fail(w + ".uri", "'" + u + "' is not a relative reference to a file (only those and data: URIs are read)");
    const std::optional<std::string> decoded = percent_decode(u);
    if (!decoded) fail(w + ".uri", "'" + u + "' has a malformed percent escape");
    if ((*decoded)[0] == '/')
      fail(w + ".uri", "'" + u + "' is an absolute path; glTF names its files relative to itself");
    files_.push_back({w, u, *decoded, buffer, buffer ? o.at("byteLength").get<uint64_t>() : 0});
  }

  void buffer(const json& o, const std::string& w) {
    integer(o, "byteLength", w, 1, max_bytes_, true);
    if (member(o, "uri")) return uri(o, w, true);
    if (!binary_) fail(w, "has no uri");
    if (w != "buffers[0]") fail(w, "has no uri (only a GLB's first buffer is its BIN chunk)");
  }

  void image(const json& o, const std::string& w) {
    const bool has_uri = member(o, "uri"), has_view = member(o, "bufferView");
    if (has_uri == has_view) fail(w, "must have either a uri or a bufferView");
    string(o, "mimeType", w, {"image/jpeg", "image/png"}, has_view);
    id(o, "bufferView", w, "bufferViews");
    if (has_uri) uri(o, w, false);
  }

  void texture_info(const json& o, const char* key, const std::string& where) const {
    const json* t = object(o, key, where);
    if (!t) return;
    const std::string w = dot(where, key);
    id(*t, "index", w, "textures", true);
    integer(*t, "texCoord", w, 0, UINT32_MAX);
    if (std::strcmp(key, "normalTexture") == 0) number(*t, "scale", w, -HUGE_VAL, HUGE_VAL);
    if (std::strcmp(key, "occlusionTexture") == 0) number(*t, "strength", w, 0, 1);
  }

  void material(const json& o, const std::string& w) const {
    if (const json* p = object(o, "pbrMetallicRoughness", w)) {
      const std::string pw = w + ".pbrMetallicRoughness";
      numbers(*p, "baseColorFactor", pw, 4, 0, 1);
      texture_info(*p, "baseColorTexture", pw);
      number(*p, "metallicFactor", pw, 0, 1);
      number(*p, "roughnessFactor", pw, 0, 1);
      texture_info(*p, "metallicRoughnessTexture", pw);
    }
    for (const char* t : {"normalTexture", "occlusionTexture", "emissiveTexture"}) texture_info(o, t, w);
    numbers(o, "emissiveFactor", w, 3, 0, HUGE_VAL);  // above 1 too: Ke is what this tool reads
    string(o, "alphaMode", w, {"OPAQUE", "MASK", "BLEND"});
    number(o, "alphaCutoff", w, 0, HUGE_VAL);
    boolean(o, "doubleSided", w);
    if (const json* e = object(o, "extensions", w))
      if (const json* s = object(*e, "KHR_materials_emissive_strength", w + ".extensions"))
        number(*s, "emissiveStrength", w + ".extensions.KHR_materials_emissive_strength", 0, HUGE_VAL);
  }

  void camera(const json& o, const std::string& w) const {
    const std::string type = string(o, "type", w, {"perspective", "orthographic"}, true);
    const json* c = object(o, type.c_str(), w, true);
    const std::string cw = w + "." + type;
    if (type == "perspective") {
      for (const char* k : {"yfov", "znear", "zfar", "aspectRatio"}) {
        const bool required = k[0] == 'y' || k[1] == 'n';
        number(*c, k, cw, 0, HUGE_VAL, required);
        if (const json* v = member(*c, k); v && *v == 0) fail(cw + "." + k, "must be greater than 0");
      }
    } else {
      for (const char* k : {"xmag", "ymag", "zfar", "znear"}) number(*c, k, cw, -HUGE_VAL, HUGE_VAL, true);
    }
  }

  void animation(const json& o, const std::string& w) const {
    const json* samplers = member(o, "samplers");
    if (!samplers || !samplers->is_array() || samplers->empty()) fail(w, "must have an array of samplers");
    for (size_t i = 0; i < samplers->size(); ++i) {
      const json& s = (*samplers)[i];
      const std::string sw = at(w + ".samplers", i);
      if (!s.is_object()) fail(sw, "must be an object, not " + shown(s));
      id(s, "input", sw, "accessors", true);
      id(s, "output", sw, "accessors", true);
      string(s, "interpolation", sw, {"LINEAR", "STEP", "CUBICSPLINE"});
    }
    const json* channels = member(o, "channels");
    if (!channels || !channels->is_array() || channels->empty()) fail(w, "must have an array of channels");
    for (size_t i = 0; i < channels->size(); ++i) {
      const json& c = (*channels)[i];
      const std::string cw = at(w + ".channels", i);
      if (!c.is_object()) fail(cw, "must be an object, not " + shown(c));
      integer(c, "sampler", cw, 0, samplers->size() - 1, true);
      const json* t = object(c, "target", cw, true);
      id(*t, "node", cw + ".target", "nodes");
      string(*t, "path", cw + ".target", {"translation", "rotation", "scale", "weights"}, true);
    }
  }

  // glTF's nodes form disjoint strict trees: no node is a child twice or of two parents, none is
  // its own ancestor, and a scene lists only roots (a DAG would expand exponentially).
  void trees() const {
    const size_t n = count("nodes");
    std::vector<int64_t> parent(n, -1);
    const json* nodes = member(doc_, "nodes");
    for (size_t i = 0; i < n; ++i) {
      const json* c = member((*nodes)[i], "children");
      if (!c) continue;
      for (const json& v : *c) {
        const uint64_t k = v.get<uint64_t>();
        if (k == i) fail(at("nodes", k), "is its own child");
        if (parent[k] >= 0)
          fail(at("nodes", k), "is a child of both nodes[" + std::to_string(parent[k]) + "] and nodes[" +
                                   std::to_string(i) + "]: glTF nodes form disjoint trees");
        parent[k] = int64_t(i);
      }
    }
    // Every node must be reached from a root (one with no parent); the rest hang on a cycle.
    std::vector<bool> reached(n, false);
    std::vector<size_t> stack;
    for (size_t i = 0; i < n; ++i)
      if (parent[i] < 0) stack.push_back(i);
    while (!stack.empty()) {
      const size_t i = stack.back();
      stack.pop_back();
      reached[i] = true;
      if (const json* c = member((*nodes)[i], "children"))
        for (const json& v : *c) stack.push_back(v.get<size_t>());
    }
    for (size_t i = 0; i < n; ++i) {
      if (reached[i]) continue;
      std::vector<bool> up(n, false);
      size_t k = i;
      while (!up[k]) up[k] = true, k = size_t(parent[k]);
      fail(at("nodes", k), "is its own ancestor: its children form a cycle");
    }
    each_scene_root([&](const std::string& w, size_t r) {
      if (parent[r] >= 0)
        fail(w, "nodes[" + std::to_string(r) + "] is a child of nodes[" + std::to_string(parent[r]) + "], not a root");
    });
  }
  template <class F>
  void each_scene_root(F check) const {
    const json* scenes = member(doc_, "scenes");
    if (!scenes) return;
    for (size_t s = 0; s < scenes->size(); ++s)
      if (const json* r = member((*scenes)[s], "nodes"))
        for (size_t k = 0; k < r->size(); ++k) check(at(at("scenes", s) + ".nodes", k), (*r)[k].get<size_t>());
  }

  const std::string& path_;
  const json& doc_;
  const bool binary_;
  const uint64_t max_bytes_;
  std::vector<GltfFile> files_;
};

uint32_t le32(const std::string& d, size_t at) {
  uint32_t x;
  std::memcpy(&x, d.data() + at, 4);
  return x;  // glTF is little-endian, as are the hosts this builds for
}

}  // namespace

std::string_view gltf_json_text(const std::string& path, const std::string& data, bool binary) {
  if (!binary) return data;
  const auto bad = [&](const std::string& what) {
    return InputError(path, 0, "not a readable glTF 2.0 file: " + what);
  };
  if (data.size() < 20) throw bad("shorter than a GLB header and its JSON chunk header (20 bytes)");
  if (le32(data, 4) != 2) throw bad("GLB version " + std::to_string(le32(data, 4)) + ", not 2");
  const uint64_t length = le32(data, 8), json_length = le32(data, 12);
  if (length > data.size())
    throw bad("its header gives a length of " + std::to_string(length) + " bytes, the file has " +
              std::to_string(data.size()));
  if (le32(data, 16) != 0x4E4F534A) throw bad("its first chunk is not JSON");
  if (json_length < 1 || 20 + json_length > length) throw bad("its JSON chunk runs past the end of the GLB");
  return std::string_view(data).substr(20, size_t(json_length));
}

std::vector<GltfFile> validate_gltf_json(const std::string& path, std::string_view text, bool binary,
                                         uint64_t max_buffer_bytes) {
  check_depth(path, text, binary);
  json doc;
  try {
    doc = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    std::string what = e.what();
    if (what.rfind("[json.exception.", 0) == 0 && what.find("] ") != std::string::npos)
      what.erase(0, what.find("] ") + 2);
    throw InputError(path, 0, "not a readable glTF 2.0 file: " + what);
  }
  return Validator(path, doc, binary, max_buffer_bytes).run();
}

}  // namespace tpde
