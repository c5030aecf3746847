// The PLY reader (see ply_reader.h).
#include "output/ply_reader.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <istream>
#include <set>
#include <sstream>

#include <tpde/load.h>

namespace tpde {
namespace {

constexpr double kMaxListLength = 65536;
constexpr uint64_t kMaxHeader = uint64_t(16) << 20;  // 16 MiB: comments are kept, so an endless header stops early

// The byte size of a PLY type, or 0 when the name is no PLY type.
size_t type_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

bool is_integer_type(const std::string& t) {
  return type_size(t) && t.find("float") == std::string::npos && t != "double";
}

// The range of an integer type, so that ASCII values are held to what the type can hold.
void integer_range(const std::string& t, double& lo, double& hi) {
  const size_t n = type_size(t);
  const bool is_unsigned = t[0] == 'u';
  hi = is_unsigned ? std::ldexp(1.0, int(8 * n)) - 1 : std::ldexp(1.0, int(8 * n - 1)) - 1;
  lo = is_unsigned ? 0 : -std::ldexp(1.0, int(8 * n - 1));
}

// A binary value's type as a code, read once per property instead of once per value: a result of
// 200 k vertices holds 13 M values.
enum class Bin : uint8_t { I8, U8, I16, U16, I32, U32, F32, F64 };
Bin bin_type(const std::string& t) {
  if (t == "char" || t == "int8") return Bin::I8;
  if (t == "uchar" || t == "uint8") return Bin::U8;
  if (t == "short" || t == "int16") return Bin::I16;
  if (t == "ushort" || t == "uint16") return Bin::U16;
  if (t == "int" || t == "int32") return Bin::I32;
  if (t == "uint" || t == "uint32") return Bin::U32;
  if (t == "float" || t == "float32") return Bin::F32;
  return Bin::F64;
}
double read_bin(const char* p, Bin b) {
  auto get = [&](auto v) {
    std::memcpy(&v, p, sizeof v);
    return double(v);
  };
  switch (b) {
    case Bin::I8:
      return get(int8_t());
    case Bin::U8:
      return get(uint8_t());
    case Bin::I16:
      return get(int16_t());
    case Bin::U16:
      return get(uint16_t());
    case Bin::I32:
      return get(int32_t());
    case Bin::U32:
      return get(uint32_t());
    case Bin::F32:
      return get(float());
    case Bin::F64:
      break;
  }
  return get(double());
}
double read_binary(const char* p, const std::string& t) { return read_bin(p, bin_type(t)); }

// a * b + c, false where it does not fit in 64 bits.
bool mul_add(uint64_t a, uint64_t b, uint64_t c, uint64_t& out) {
  uint64_t m;
  return !__builtin_mul_overflow(a, b, &m) && !__builtin_add_overflow(m, c, &out);
}

class Parser {
 public:
  Parser(std::istream& in, const std::string& name, const std::string& kind, const TextLimits& limits)
      : in_(in), name_(name), kind_(kind), limits_(limits) {}

  PlyFile run() {
    header();
    body();
    return std::move(f_);
  }

 private:
  [[noreturn]] void fail(long line, const std::string& what) const {
    throw InputError(name_, line, "not a readable " + kind_ + ": " + what);
  }

  // One header line without its LF (and CR), capped; false at the end of the input.
  bool header_line(std::string& line, size_t cap) {
    line.clear();
    for (;;) {
      const int c = in_.rdbuf()->sbumpc();
      if (c == std::char_traits<char>::eof()) return !line.empty();
      ++bytes_;
      if (c == '\n') break;
      if (line.size() >= cap && line_ == 0) fail(0, "it does not begin with a 'ply' line");
      if (line.size() >= cap) fail(line_ + 1, "a header line longer than " + std::to_string(cap) + " bytes");
      line.push_back(char(c));
    }
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  }

  void header() {
    std::string line;
    if (!header_line(line, 4) || line != "ply") fail(0, "it does not begin with a 'ply' line");
    line_ = 1;
    std::vector<long> element_lines;
    for (;;) {
      bool ended = false;
      if (!header_line(line, size_t(limits_.max_line))) fail(line_, "the header has no end_header line");
      ++line_;
      if (bytes_ > kMaxHeader)
        fail(line_, "a header longer than " + std::to_string(kMaxHeader) + " bytes (an endless input?)");
      std::istringstream l(line);
      std::string k;
      l >> k;
      std::vector<std::string> words;
      for (std::string w; l >> w;) words.push_back(w);
      if (k == "end_header") {
        if (!words.empty()) fail(line_, "words after end_header");
        ended = true;
      } else if (k == "format") {
        if (!f_.format.empty()) fail(line_, "a second format line");
        if (words.size() != 2 || words[1] != "1.0" || (words[0] != "binary_little_endian" && words[0] != "ascii"))
          fail(line_, "the format must be 'ascii 1.0' or 'binary_little_endian 1.0'");
        f_.format = words[0];
      } else if (k == "comment") {
        const size_t at = line.find("comment") + 7;
        f_.comments.push_back(at < line.size() ? line.substr(at + 1) : std::string());
      } else if (k == "obj_info") {
      } else if (k == "element") {
        if (f_.format.empty()) fail(line_, "an element before the format line");
        if (words.size() != 2) fail(line_, "an element line needs a name and a count");
        for (const auto& e : f_.elements)
          if (e.name == words[0]) fail(line_, "a second element '" + words[0] + "'");
        const std::string& n = words[1];
        if (n.empty() || n.size() > 19 || n.find_first_not_of("0123456789") != std::string::npos)
          fail(line_, "the element count '" + n + "' is not a whole number below 10^19");
        PlyElement e;
        e.name = words[0];
        e.count = size_t(std::strtoull(n.c_str(), nullptr, 10));
        f_.elements.push_back(e);
        element_lines.push_back(line_);
      } else if (k == "property") {
        if (f_.elements.empty()) fail(line_, "a property before any element");
        PlyElement& e = f_.elements.back();
        PlyProperty p;
        if (!words.empty() && words[0] == "list") {
          if (words.size() != 4) fail(line_, "a list property needs a count type, an item type and a name");
          p.count_type = words[1], p.type = words[2], p.name = words[3];
          if (!is_integer_type(p.count_type))
            fail(line_, "the list count type '" + p.count_type + "' is not an integer type");
        } else {
          if (words.size() != 2) fail(line_, "a property needs a type and a name");
          p.type = words[0], p.name = words[1];
        }
        if (!type_size(p.type)) fail(line_, "unknown type '" + p.type + "'");
        for (const auto& q : e.properties)
          if (q.name == p.name) fail(line_, "a second property '" + p.name + "' in element '" + e.name + "'");
        if (e.name == "vertex" && !p.count_type.empty()) fail(line_, "a list property in the vertex element");
        if (e.name == "face" && !p.count_type.empty()) {
          if (p.name != "vertex_indices" && p.name != "vertex_index")
            fail(line_, "a face list other than vertex_indices ('" + p.name + "')");
          if (!is_integer_type(p.type)) fail(line_, "vertex_indices of type '" + p.type + "', not an integer type");
        }
        e.properties.push_back(p);
      } else {
        fail(line_, "an unknown header line '" + line.substr(0, 40) + "'");
      }
      if (ended) break;
    }
    if (f_.format.empty()) fail(line_, "no format line");
    for (size_t i = 0; i < f_.elements.size(); ++i) {
      const PlyElement& e = f_.elements[i];
      if (e.properties.empty()) fail(element_lines[i], "element '" + e.name + "' has no properties");
      if (e.name == "face") {
        size_t lists = 0;
        for (const auto& p : e.properties) lists += !p.count_type.empty();
        if (lists != 1) fail(element_lines[i], "the face element needs one vertex_indices list");
      }
    }
    f_.header_bytes = size_t(bytes_);
  }

  // The body, read whole (capped), then checked against the least the header asks for before
  // anything is allocated for it.
  void body() {
    const bool ascii = f_.format == "ascii";
    uint64_t least = 0;  // binary: bytes; ASCII: values, each at least one character and a separator
    for (const PlyElement& e : f_.elements) {
      uint64_t per = 0;
      for (const auto& p : e.properties) {
        const uint64_t items = e.name == "face" && !p.count_type.empty() ? 3 : 0;  // a face has 3 corners at least
        per += ascii ? 1 + items
                     : (p.count_type.empty() ? type_size(p.type) : type_size(p.count_type) + items * type_size(p.type));
      }
      if (!mul_add(e.count, per, least, least)) fail(0, "element '" + e.name + "' is larger than any file");
    }
    if (least > (ascii ? limits_.max_bytes / 2 : limits_.max_bytes))  // refused before reading a body that large
      fail(0, "the header's elements need more than the " + std::to_string(limits_.max_bytes) +
                  " bytes a result file may have");
    std::string data;
    char buf[1 << 16];
    while (in_) {
      in_.read(buf, sizeof buf);
      data.append(buf, size_t(in_.gcount()));
      if (bytes_ + data.size() > limits_.max_bytes)
        fail(0, "more than the " + std::to_string(limits_.max_bytes) +
                    " bytes a result file may have (an endless input?)");
    }
    if (in_.bad()) fail(0, std::string("read failed (") + std::strerror(errno) + ")");
    const uint64_t have = ascii ? (data.size() + 1) / 2 : data.size();
    if (least > have)
      fail(0, "the body ends early: the header's elements need at least " + std::to_string(least) +
                  (ascii ? " values" : " bytes") + ", the file holds " + std::to_string(have));
    if (ascii) {
      uint64_t run = 0;
      for (char c : data)
        if (c == '\n')
          run = 0;
        else if (++run > limits_.max_line)
          fail(0, "a body line longer than " + std::to_string(limits_.max_line) + " bytes");
    }
    data_ = &data;
    for (const PlyElement& e : f_.elements) {
      const bool vertex = e.name == "vertex", face = e.name == "face";
      std::vector<std::vector<double>*> columns;
      for (const auto& p : e.properties) {
        columns.push_back(vertex ? &f_.vertex[p.name] : nullptr);
        if (vertex) columns.back()->reserve(e.count);
      }
      // A binary element without lists: fixed-size records, read by their types' codes.
      bool fixed = f_.format != "ascii";
      for (const auto& p : e.properties) fixed = fixed && p.count_type.empty();
      if (fixed) {
        std::vector<Bin> code;
        std::vector<size_t> offset;
        size_t stride = 0;
        for (const auto& p : e.properties)
          code.push_back(bin_type(p.type)), offset.push_back(stride), stride += type_size(p.type);
        const std::string& d = *data_;
        const size_t room = stride ? (d.size() - at_) / stride : e.count;
        if (room < e.count) fail(0, where(e, room) + "the binary body ends early");
        for (size_t i = 0; i < e.count; ++i, at_ += stride)
          for (size_t k = 0; k < code.size(); ++k)
            if (columns[k]) columns[k]->push_back(read_bin(d.data() + at_ + offset[k], code[k]));
        continue;
      }
      for (size_t i = 0; i < e.count; ++i)
        for (size_t k = 0; k < e.properties.size(); ++k) {
          const PlyProperty& p = e.properties[k];
          if (p.count_type.empty()) {
            const double v = next(p.type, e, i);
            if (columns[k]) columns[k]->push_back(v);
            continue;
          }
          const double count = next(p.count_type, e, i);
          if (!(count >= 0 && count <= kMaxListLength))
            fail(0, where(e, i) + "a list of " + std::to_string(count) + " items");
          if (face && count < 3) fail(0, where(e, i) + "a face of " + std::to_string(int(count)) + " corners");
          if (!face) {
            for (size_t j = 0; j < size_t(count); ++j) next(p.type, e, i);
            continue;
          }
          std::vector<int64_t> items(static_cast<size_t>(count));
          for (auto& x : items) x = int64_t(next(p.type, e, i));  // an integer type of at most 32 bits
          f_.faces.push_back(std::move(items));
        }
    }
    if (!ascii) {
      if (at_ != data.size()) fail(0, std::to_string(data.size() - at_) + " bytes after the body");
      f_.body_bytes = at_;
    } else {
      while (at_ < data.size() && std::strchr(" \t\r\n", data[at_]) && data[at_]) ++at_;
      if (at_ != data.size()) fail(0, "data after the ASCII body");
      f_.body_bytes = data.size();
    }
    data_ = nullptr;
  }

  static std::string where(const PlyElement& e, size_t i) { return e.name + " " + std::to_string(i) + ": "; }

  // The next value, of type t, of element e's i-th item.
  double next(const std::string& t, const PlyElement& e, size_t i) {
    const std::string& d = *data_;
    if (f_.format != "ascii") {
      const size_t n = type_size(t);
      if (d.size() - at_ < n) fail(0, where(e, i) + "the binary body ends early");
      const double v = read_binary(d.data() + at_, t);
      at_ += n;
      return v;
    }
    while (at_ < d.size() && (d[at_] == ' ' || d[at_] == '\t' || d[at_] == '\r' || d[at_] == '\n')) ++at_;
    size_t end = at_;
    while (end < d.size() && !(d[end] == ' ' || d[end] == '\t' || d[end] == '\r' || d[end] == '\n')) ++end;
    if (end == at_) fail(0, where(e, i) + "the ASCII body ends early");
    const std::string token = d.substr(at_, end - at_);
    at_ = end;
    char* stop = nullptr;
    const double v = std::strtod(token.c_str(), &stop);
    if (stop != token.c_str() + token.size() || !std::isfinite(v))
      fail(0, where(e, i) + "'" + token.substr(0, 40) + "' is not a finite number");
    if (is_integer_type(t)) {
      double lo, hi;
      integer_range(t, lo, hi);
      if (v != std::floor(v) || v < lo || v > hi) fail(0, where(e, i) + "'" + token.substr(0, 40) + "' is not a " + t);
    }
    return v;
  }

  std::istream& in_;
  const std::string& name_;
  const std::string kind_;
  const TextLimits limits_;
  PlyFile f_;
  uint64_t bytes_ = 0;
  long line_ = 0;
  const std::string* data_ = nullptr;
  size_t at_ = 0;
};

}  // namespace

const PlyElement* PlyFile::element(const std::string& name) const {
  for (const auto& e : elements)
    if (e.name == name) return &e;
  return nullptr;
}

PlyFile parse_ply(const std::string& bytes, const std::string& name) {
  std::istringstream in(bytes);
  return Parser(in, name, "PLY", TextLimits{}).run();
}

PlyFile read_ply(const std::string& path, const std::string& kind, const TextLimits& limits) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, 0, "is a folder, not a " + kind);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, std::string("cannot be read (") + std::strerror(errno) + ")");
  return Parser(in, path, kind, limits).run();
}

}  // namespace tpde
