// The OBJ pre-scan (obj_prescan.h): one pass over the lines, tokenized as tinyobjloader does.
#include "scene/obj_prescan.h"

#include <cfloat>
#include <cmath>
#include <sstream>

#include <tpde/load.h>

#include "scene/text_tokens.h"

namespace tpde {
namespace {

// Checks one index of a face corner against the count of elements declared so far.
void check_index(const std::string& path, long line, std::string_view tok, long count, const char* what) {
  long idx = 0;
  if (!parse_long(tok, &idx))
    throw InputError(path, line, std::string("bad ") + what + " index '" + std::string(tok) + "'");
  if (idx == 0 || idx > count || idx < -count)
    throw InputError(path, line,
                     std::string(what) + " index " + std::to_string(idx) + " out of range (" + std::to_string(count) +
                         " defined so far)");
}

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

// One `v`, `vn` or `vt` line: its numbers must be readable, finite, and (for the two that become
// floats) within the float range, so that nothing turns into an infinity later.
void scan_numbers(const std::string& path, long lineno, const std::vector<std::string_view>& t,
                  std::vector<double>* keep) {
  const std::string_view k = t[0];
  const size_t need = k == "vt" ? 1 : 3;
  if (t.size() < need + 1)
    throw InputError(path, lineno, "'" + std::string(k) + "' needs " + std::to_string(need) + " numbers");
  for (size_t i = 1; i <= need; ++i) {
    double x;
    if (!parse_double(t[i], &x) || !std::isfinite(x))
      throw InputError(path, lineno,
                       "'" + std::string(k) + "' has a non-finite or unreadable number '" + std::string(t[i]) + "'");
    if (keep && !(std::fabs(x) <= double(FLT_MAX)))
      throw InputError(path, lineno,
                       "'" + std::string(k) + "' number " + std::string(t[i]) +
                           " does not fit a float (at most 3.4e38 in magnitude)");
    if (keep) keep->push_back(x);
  }
}

// One `f` line: every corner v, v/t, v//n or v/t/n, each index within what is defined so far.
void scan_face(const std::string& path, long lineno, const std::vector<std::string_view>& t, long nv, long nvt,
               long nvn) {
  if (t.size() < 4) throw InputError(path, lineno, "a face needs at least 3 vertices");
  for (size_t i = 1; i < t.size(); ++i) {
    std::string_view parts[3];
    int p = 0;
    size_t b = 0;
    const std::string_view c = t[i];
    for (size_t j = 0; j <= c.size(); ++j) {
      if (j < c.size() && c[j] != '/') continue;
      if (p > 2) throw InputError(path, lineno, "bad face corner '" + std::string(c) + "'");
      parts[p++] = c.substr(b, j - b);
      b = j + 1;
    }
    check_index(path, lineno, parts[0], nv, "vertex");
    if (!parts[1].empty()) check_index(path, lineno, parts[1], nvt, "texture coordinate");
    if (!parts[2].empty()) check_index(path, lineno, parts[2], nvn, "normal");
  }
}

}  // namespace

ObjPrescan prescan_obj(const std::string& path, const std::string& text) {
  ObjPrescan pre;
  long nv = 0, nvt = 0, nvn = 0;
  std::vector<std::string_view> t;
  for_each_line(text, [&](long lineno, std::string_view line) {
    if (line.rfind("# tpde-camera ", 0) == 0 && !pre.camera) {
      pre.camera = parse_camera_comment(line);
      pre.camera_line = lineno;
    }
    split_tokens(line, t);
    if (t.empty() || t[0][0] == '#') return;
    const std::string_view k = t[0];
    if (k == "v" || k == "vn" || k == "vt") {
      scan_numbers(path, lineno, t, k == "v" ? &pre.xyz : k == "vn" ? &pre.nxyz : nullptr);
      (k == "v" ? nv : k == "vt" ? nvt : nvn)++;
    } else if (k == "f") {
      scan_face(path, lineno, t, nv, nvt, nvn);
      if (t.size() - 1 > 255) pre.big_faces.emplace(pre.faces, uint32_t(t.size() - 1));
      ++pre.faces;
    } else if (k == "mtllib") {
      for (size_t i = 1; i < t.size(); ++i) pre.mtllibs.emplace(std::string(t[i]), lineno);
    }
  });
  return pre;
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
