// The OBJ parser (obj_parser.h): one pass over the lines, each split into tokens once.
#include "scene/obj_parser.h"

#include <cfloat>
#include <cmath>
#include <set>
#include <sstream>

#include <tpde/load.h>

#include "scene/text_tokens.h"

namespace tpde {
namespace {

// "# tpde-camera eye X Y Z target X Y Z up X Y Z fov F", as tpde-scene writes for the Cornell box.
std::optional<Camera> parse_camera_comment(std::string_view line) {
  std::istringstream l{std::string(line.substr(std::string_view("# tpde-camera ").size()))};
  std::string k1, k2, k3, k4;
  Camera c;
  if (l >> k1 >> c.eye.x >> c.eye.y >> c.eye.z >> k2 >> c.target.x >> c.target.y >> c.target.z >> k3 >> c.up.x >>
          c.up.y >> c.up.z >> k4 >> c.fov_degrees &&
      k1 == "eye" && k2 == "target" && k3 == "up" && k4 == "fov")
    return c;
  return std::nullopt;
}

// The `mtllib` file names after the keyword: separated by spaces, a backslash escaping the next
// character (so names may hold spaces), as tinyobjloader splits them.
std::vector<std::string> mtllib_names(std::string_view rest) {
  std::vector<std::string> names(1);
  for (size_t i = 0; i < rest.size(); ++i) {
    if (rest[i] == '\\' && i + 1 < rest.size()) {
      names.back() += rest[++i];
    } else if (rest[i] == ' ') {
      if (!names.back().empty()) names.emplace_back();
    } else {
      names.back() += rest[i];
    }
  }
  if (names.back().empty()) names.pop_back();
  return names;
}

class Parser {
 public:
  Parser(const std::string& path, MtlReader& mtl, std::vector<std::string>& warnings)
      : path_(path), mtl_(mtl), warnings_(warnings) {}

  void line(long lineno, std::string_view text) {
    line_ = lineno;
    if (text.rfind("# tpde-camera ", 0) == 0 && !out_.camera) {
      out_.camera = parse_camera_comment(text);
      out_.camera_line = lineno;
    }
    split_tokens(text, t_);
    if (t_.empty() || t_[0][0] == '#') return;
    const std::string_view k = t_[0];
    if (k == "v") {
      numbers(3, &out_.xyz);
    } else if (k == "vn") {
      numbers(3, &out_.nxyz);
    } else if (k == "vt") {
      texcoord();
    } else if (k == "f") {
      face();
    } else if (k == "l" || k == "p") {
      for (size_t i = 1; i < t_.size(); ++i) corner(t_[i]);  // checked, then dropped: no area
    } else if (k == "g" || k == "o") {
      group(k == "o" ? std::string(rest_of(text)) : joined_names());
    } else if (k == "usemtl") {
      usemtl(t_.size() > 1 ? std::string(t_[1]) : std::string());
    } else if (k == "mtllib") {
      mtllib(rest_of(text));
    }
  }

  ObjFile finish() {
    flush_group();
    return std::move(out_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw InputError(path_, line_, what); }
  std::string keyword() const { return "'" + std::string(t_[0]) + "'"; }

  // The rest of the line after the keyword (t_[0]) and the one blank that ends it.
  std::string_view rest_of(std::string_view line) const {
    const size_t at = size_t(t_[0].data() - line.data()) + t_[0].size() + 1;
    return at < line.size() ? line.substr(at) : std::string_view();
  }

  std::string joined_names() const {
    std::string name;
    for (size_t i = 1; i < t_.size(); ++i) (name += i > 1 ? " " : "") += t_[i];
    return name;
  }

  // A number token: readable, finite and within the float range (every number becomes a float
  // somewhere), so that nothing turns into an infinity later.
  double number(size_t i) const {
    double x;
    if (!parse_double(t_[i], &x) || !std::isfinite(x))
      fail(keyword() + " has a non-finite or unreadable number '" + std::string(t_[i]) + "'");
    if (!(std::fabs(x) <= double(FLT_MAX)))
      fail(keyword() + " number " + std::string(t_[i]) + " does not fit a float (at most 3.4e38 in magnitude)");
    return x;
  }

  // `v x y z [w]` or `vn x y z`: the first three numbers (a `v` may carry more: w, or a colour).
  void numbers(size_t need, std::vector<double>* keep) {
    if (t_.size() < need + 1) fail(keyword() + " needs " + std::to_string(need) + " numbers");
    for (size_t i = 1; i <= need; ++i) keep->push_back(number(i));
  }

  // `vt u [v [w]]`: v is 0 when left out, w is not used.
  void texcoord() {
    if (t_.size() < 2) fail("'vt' needs 1 or 2 numbers");
    const double u = number(1), v = t_.size() > 2 ? number(2) : 0.0;
    out_.texcoords.push_back(float2{float(u), float(v)});
  }

  // One index of a corner, against the count of elements defined so far: 0-based.
  int32_t index(std::string_view tok, size_t count, const char* what) const {
    long idx = 0;
    if (!parse_long(tok, &idx)) fail(std::string("bad ") + what + " index '" + std::string(tok) + "'");
    const long n = long(count);
    if (idx == 0 || idx > n || idx < -n)
      fail(std::string(what) + " index " + std::to_string(idx) + " out of range (" + std::to_string(n) +
           " defined so far)");
    return int32_t(idx > 0 ? idx - 1 : n + idx);
  }

  // v, v/t, v//n or v/t/n (indices of a `v`, a `vt` and a `vn`): only the texture index may be
  // left out, and only before a normal index.
  ObjCorner corner(std::string_view c) const {
    std::string_view parts[3];
    int p = 0;
    size_t b = 0;
    bool bad = false;
    for (size_t j = 0; j <= c.size() && !bad; ++j) {
      if (j < c.size() && c[j] != '/') continue;
      bad = p > 2;
      if (!bad) parts[p++] = c.substr(b, j - b);
      b = j + 1;
    }
    if (bad || (p == 2 && parts[1].empty()) || (p == 3 && parts[2].empty()))
      fail("bad corner '" + std::string(c) + "' (a corner is v, v/t, v//n or v/t/n)");
    ObjCorner k;
    k.v = uint32_t(index(parts[0], out_.xyz.size() / 3, "vertex"));
    k.vt = p > 1 && !parts[1].empty() ? index(parts[1], out_.texcoords.size(), "texture coordinate") : -1;
    k.vn = p > 2 ? index(parts[2], out_.nxyz.size() / 3, "normal") : -1;
    return k;
  }

  void face() {
    if (t_.size() < 4) fail("a face needs at least 3 vertices");
    for (size_t i = 1; i < t_.size(); ++i) group_.corners.push_back(corner(t_[i]));
    group_.sizes.push_back(uint32_t(t_.size() - 1));
    group_.materials.push_back(material_);
  }

  void flush_group() {
    if (!group_.sizes.empty()) out_.groups.push_back(std::move(group_));
    group_ = ObjGroup{};
  }

  void group(std::string name) {
    flush_group();
    group_.name = std::move(name);
  }

  void usemtl(const std::string& name) {
    material_ = mtl_.find(name);
    if (material_ < 0 && unknown_.insert(name).second)
      warnings_.push_back(path_ + ":" + std::to_string(line_) + ": material '" + name +
                          "' is not defined in any MTL file read so far");
  }

  // Every file named is read once; a missing one is a warning and its materials are unknown.
  void mtllib(std::string_view rest) {
    const std::vector<std::string> names = mtllib_names(rest);
    if (names.empty()) warnings_.push_back(path_ + ":" + std::to_string(line_) + ": mtllib names no file");
    for (const std::string& n : names)
      if (libs_.insert(n).second && !mtl_.load(n))
        warnings_.push_back(path_ + ":" + std::to_string(line_) + ": material file '" + n + "' not found");
  }

  const std::string& path_;
  MtlReader& mtl_;
  std::vector<std::string>& warnings_;
  ObjFile out_;
  ObjGroup group_;
  int32_t material_ = -1;
  long line_ = 0;
  std::vector<std::string_view> t_;
  std::set<std::string> libs_, unknown_;
};

}  // namespace

ObjFile parse_obj(const std::string& path, const std::string& text, MtlReader& mtl,
                  std::vector<std::string>& warnings) {
  Parser p(path, mtl, warnings);
  for_each_line(text, [&](long lineno, std::string_view line) { p.line(lineno, line); });
  return p.finish();
}

long line_of_element(const std::string& text, const char* key, uint64_t index) {
  long found = 0;
  uint64_t seen = 0;
  std::vector<std::string_view> t;
  for_each_line(text, [&](long lineno, std::string_view line) {
    if (found) return;
    split_tokens(line, t);
    if (!t.empty() && t[0] == key && seen++ == index) found = lineno;
  });
  return found;
}

}  // namespace tpde
