// The PLY reader (see ply_reader.h).
#include "output/ply_reader.h"

#include <cstring>
#include <fstream>
#include <sstream>

namespace tpde {
namespace {

size_t type_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  throw std::runtime_error("PLY: unknown type '" + t + "'");
}

double read_binary(const char* p, const std::string& t) {
  auto get = [&](auto v) {
    std::memcpy(&v, p, sizeof v);
    return double(v);
  };
  if (t == "char" || t == "int8") return get(int8_t());
  if (t == "uchar" || t == "uint8") return get(uint8_t());
  if (t == "short" || t == "int16") return get(int16_t());
  if (t == "ushort" || t == "uint16") return get(uint16_t());
  if (t == "int" || t == "int32") return get(int32_t());
  if (t == "uint" || t == "uint32") return get(uint32_t());
  if (t == "float" || t == "float32") return get(float());
  return get(double());
}

// Reads one value of type t at `at` (binary) or the next token (ASCII).
struct Cursor {
  const std::string& bytes;
  size_t at;
  bool ascii;
  std::istringstream text;
  double next(const std::string& t) {
    if (ascii) {
      double v;
      if (!(text >> v)) throw std::runtime_error("PLY: the ASCII body ends early");
      return v;
    }
    const size_t n = type_size(t);
    if (at + n > bytes.size()) throw std::runtime_error("PLY: the binary body ends early");
    const double v = read_binary(bytes.data() + at, t);
    at += n;
    return v;
  }
};

}  // namespace

const PlyElement* PlyFile::element(const std::string& name) const {
  for (const auto& e : elements)
    if (e.name == name) return &e;
  return nullptr;
}

PlyFile parse_ply(const std::string& bytes) {
  PlyFile f;
  const size_t end = bytes.find("end_header\n");
  if (bytes.rfind("ply\n", 0) != 0 || end == std::string::npos) throw std::runtime_error("PLY: no header");
  f.header_bytes = end + 11;
  std::istringstream h(bytes.substr(0, end));
  std::string line;
  while (std::getline(h, line)) {
    std::istringstream l(line);
    std::string k;
    l >> k;
    if (k == "format") {
      std::string version;
      l >> f.format >> version;
    } else if (k == "comment") {
      f.comments.push_back(line.substr(8));
    } else if (k == "element") {
      PlyElement e;
      l >> e.name >> e.count;
      f.elements.push_back(e);
    } else if (k == "property") {
      if (f.elements.empty()) throw std::runtime_error("PLY: a property before any element");
      PlyProperty p;
      std::string t;
      l >> t;
      if (t == "list") l >> p.count_type >> p.type >> p.name;
      else p.type = t, l >> p.name;
      f.elements.back().properties.push_back(p);
    }
  }
  if (f.format != "binary_little_endian" && f.format != "ascii") throw std::runtime_error("PLY: format " + f.format);
  Cursor c{bytes, f.header_bytes, f.format == "ascii", std::istringstream(bytes.substr(f.header_bytes))};
  for (const PlyElement& e : f.elements)
    for (size_t i = 0; i < e.count; ++i)
      for (const PlyProperty& p : e.properties) {
        if (p.count_type.empty()) {
          const double v = c.next(p.type);
          if (e.name == "vertex") f.vertex[p.name].push_back(v);
          continue;
        }
        const double count = c.next(p.count_type);
        if (!(count >= 0 && count <= 65536)) throw std::runtime_error("PLY: a face of " + std::to_string(count) + " corners");
        const size_t n = size_t(count);
        std::vector<int64_t> items(n);
        for (auto& x : items) x = int64_t(c.next(p.type));
        if (e.name == "face") f.faces.push_back(std::move(items));
      }
  if (!c.ascii) {
    if (c.at != bytes.size()) throw std::runtime_error("PLY: " + std::to_string(bytes.size() - c.at) + " bytes after the body");
    f.body_bytes = c.at - f.header_bytes;
  } else {
    std::string rest;
    if (c.text >> rest) throw std::runtime_error("PLY: data after the ASCII body");
    f.body_bytes = bytes.size() - f.header_bytes;
  }
  return f;
}

PlyFile read_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  return parse_ply(std::string(std::istreambuf_iterator<char>(in), {}));
}

}  // namespace tpde
