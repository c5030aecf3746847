// MTL pre-scan and reading (mtl_reader.h).
#include "scene/mtl_reader.h"

#include <cfloat>
#include <cmath>
#include <sstream>

#include <tpde/load.h>

#include "scene/text_file.h"
#include "scene/text_tokens.h"

namespace tpde {
namespace {

// A material's name as tinyobjloader takes it: everything after "newmtl" and one blank, with
// trailing blanks removed (names may contain spaces).
std::string newmtl_name(std::string_view line) {
  while (!line.empty() && is_token_space(line.front())) line.remove_prefix(1);
  std::string_view name = line.substr(std::min<size_t>(7, line.size()));
  while (!name.empty() && is_token_space(name.back())) name.remove_suffix(1);
  return std::string(name);
}

// Checks a `Kd` or `Ke` line (t[0] is the keyword) and returns its three values' text: the MTL
// format allows one number for all three channels, or three.
std::string check_colour(const std::string& file, long lineno, const std::vector<std::string_view>& t) {
  const std::string k(t[0]);
  if (t.size() != 2 && t.size() != 4)
    throw InputError(file, lineno, "'" + k + "' needs 1 or 3 numbers (r g b); spectral and xyz forms are not read");
  double v[3];
  for (size_t i = 1; i < t.size(); ++i) {
    if (!parse_double(t[i], &v[i - 1]) || !std::isfinite(v[i - 1]))
      throw InputError(file, lineno, "'" + k + "' has a non-finite or unreadable number '" + std::string(t[i]) + "'");
    const double x = v[i - 1];
    if (k == "Kd" && !(x >= 0 && x <= 1))
      throw InputError(file, lineno, "Kd must lie in [0, 1] (it is a reflectance), got " + std::string(t[i]));
    if (k == "Ke" && !(x == 0 || (x >= double(FLT_MIN) && x <= kMaxRadiance)))
      throw InputError(
          file, lineno,
          "Ke must be 0 or between 1.2e-38 and 1e38 (the outputs are floats and hold pi Ke), got " + std::string(t[i]));
  }
  const std::string r(t[1]);
  return t.size() == 2 ? r + " " + r + " " + r : r + " " + std::string(t[2]) + " " + std::string(t[3]);
}

}  // namespace

std::string prescan_mtl(const std::string& file, const std::string& text,
                        std::map<std::string, std::pair<std::string, long>>& defined_at) {
  std::string out;
  out.reserve(text.size() + 64);
  std::vector<std::string_view> t;
  for_each_line(text, [&](long lineno, std::string_view line) {
    split_tokens(line, t);
    if (!t.empty() && t[0] == "newmtl") defined_at.emplace(newmtl_name(line), std::make_pair(file, lineno));
    if (!t.empty() && (t[0] == "Kd" || t[0] == "Ke"))
      out += std::string(t[0]) + " " + check_colour(file, lineno, t);
    else
      out += line;
    out += '\n';  // one line out per line in: tinyobjloader's line numbers stay the file's
  });
  return out;
}

bool MtlReader::load(const std::string& name) {
  namespace fs = std::filesystem;
  const std::string file = (dir_ / name).string();
  std::error_code ec;
  if (!fs::exists(file, ec) || fs::is_directory(file, ec)) return false;
  read.push_back(file);
  std::istringstream in(prescan_mtl(file, read_text_file(file), defined_at));
  std::string warn, err;
  tinyobj::LoadMtl(&index_, &materials, &in, &warn, &err);
  warnings += warn;
  return true;
}

int32_t MtlReader::find(const std::string& material) const {
  const auto it = index_.find(material);
  return it == index_.end() ? -1 : it->second;
}

}  // namespace tpde
