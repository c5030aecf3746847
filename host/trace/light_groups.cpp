// Light groups from the --groups text (light_groups.h).
#include "trace/light_groups.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <stdexcept>

#include "trace/emitters.h"

namespace tpde {
namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  size_t from = 0;
  for (;;) {
    const size_t at = s.find(sep, from);
    std::string item = s.substr(from, at == std::string::npos ? std::string::npos : at - from);
    const size_t a = item.find_first_not_of(" \t"), b = item.find_last_not_of(" \t");
    out.push_back(a == std::string::npos ? std::string() : item.substr(a, b - a + 1));
    if (at == std::string::npos) return out;
    from = at + 1;
  }
}

bool emits(const Scene& s, const Triangle& t) { return s.materials[t.material].emits(); }

}  // namespace

std::string group_property_name(const std::string& name) {
  std::string out = name;
  for (char& c : out)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) c = '_';
  return out.empty() ? "_" : out;
}

std::vector<std::string> group_columns(const std::string& name) {
  std::vector<std::string> out;
  for (const char* q : {"irradiance_", "back_irradiance_", "irradiance_stderr_", "back_irradiance_stderr_",
                        "radiosity_", "back_radiosity_"})
    for (const char* c : {"_r", "_g", "_b"}) out.push_back(q + name + c);
  return out;
}

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The total's PLY properties (ply_writer.cpp), which no group's may repeat.
std::set<std::string> total_columns() {
  std::set<std::string> out = {"x", "y", "z", "nx", "ny", "nz", "disc_radius", "red", "green", "blue"};
  for (const char* q : {"irradiance", "radiosity", "back_irradiance", "back_radiosity", "irradiance_stderr",
                        "back_irradiance_stderr", "irradiance_bias", "back_irradiance_bias", "transmittance"})
    for (const char* c : {"_r", "_g", "_b"}) out.insert(std::string(q) + c);
  return out;
}

}  // namespace

LightGroups::LightGroups(const Scene& scene, const DistantLights& lights, const std::string& spec) {
  const bool has_sky = lights.sky[0] > 0.f || lights.sky[1] > 0.f || lights.sky[2] > 0.f;
  const bool has_sun = lights.sun && (lights.sun_irradiance[0] > 0.f || lights.sun_irradiance[1] > 0.f ||
                                      lights.sun_irradiance[2] > 0.f);
  tri_group_.assign(scene.triangles.size(), kNone);
  // The sources: emitting meshes and materials, by index, and whether they emit.
  std::vector<uint8_t> mesh_emits(scene.meshes.size(), 0), mat_emits(scene.materials.size(), 0);
  for (const Triangle& t : scene.triangles)
    if (emits(scene, t)) mesh_emits[t.mesh] = 1, mat_emits[t.material] = 1;
  std::vector<uint16_t> mesh_group(scene.meshes.size(), kNone), mat_group(scene.materials.size(), kNone);
  std::set<std::string> taken = total_columns();  // lower case
  auto add_group = [&](const std::string& given) {
    if (names_.size() >= kNone - 1) throw std::invalid_argument("too many groups");
    // Two groups whose columns meet would write one column twice: the later takes a suffix.
    const std::string name = group_property_name(given);
    auto free = [&](const std::string& n) {
      for (const std::string& c : group_columns(n))
        if (taken.count(lower(c))) return false;
      return true;
    };
    std::string n = name;
    for (int k = 2; !free(n); ++k) n = name + "_" + std::to_string(k);
    for (const std::string& c : group_columns(n)) taken.insert(lower(c));
    names_.push_back(n);
    return uint16_t(names_.size() - 1);
  };
  if (spec == "emitters" || spec == "materials") {
    const bool by_mesh = spec == "emitters";
    const size_t n = by_mesh ? scene.meshes.size() : scene.materials.size();
    for (size_t k = 0; k < n; ++k) {
      if (!(by_mesh ? mesh_emits[k] : mat_emits[k])) continue;
      const std::string& name = by_mesh ? scene.meshes[k].name : scene.materials[k].name;
      const uint16_t g = add_group(name.empty() ? (by_mesh ? "mesh" : "material") + std::to_string(k) : name);
      (by_mesh ? mesh_group : mat_group)[k] = g;
    }
    if (has_sky) sky_ = add_group("sky");
    if (has_sun) sun_ = add_group("sun");
    for (size_t t = 0; t < scene.triangles.size(); ++t) {
      const Triangle& T = scene.triangles[t];
      if (emits(scene, T)) tri_group_[t] = by_mesh ? mesh_group[T.mesh] : mat_group[T.material];
    }
  } else {
    // A list: each member claims meshes by name first, else materials, else the sky or the sun.
    std::map<std::string, std::string> owner;  // what a member claimed, for the message on a repeat
    std::vector<std::string> given_names;
    for (const std::string& item : split(spec, ';')) {
      if (item.empty()) throw std::invalid_argument("an empty group in '" + spec + "'");
      const size_t eq = item.find('=');
      const std::string name = eq == std::string::npos ? item : item.substr(0, eq);
      const std::vector<std::string> members =
          eq == std::string::npos ? std::vector<std::string>{item} : split(item.substr(eq + 1), ',');
      if (name.empty()) throw std::invalid_argument("the group '" + item + "' has no name before '='");
      if (std::find(given_names.begin(), given_names.end(), name) != given_names.end())
        throw std::invalid_argument("the group name '" + name + "' is given twice");
      given_names.push_back(name);
      const uint16_t g = add_group(name);
      for (const std::string& m : members) {
        if (owner.count(m))
          throw std::invalid_argument(owner[m] == name
                                          ? "'" + m + "' is named twice in '" + name + "'"
                                          : "'" + m + "' is in both '" + owner[m] + "' and '" + name + "'");
        owner[m] = name;
        bool found = false;
        for (size_t k = 0; k < scene.meshes.size(); ++k)
          if (mesh_emits[k] && scene.meshes[k].name == m) mesh_group[k] = g, found = true;
        if (!found)
          for (size_t k = 0; k < scene.materials.size(); ++k)
            if (mat_emits[k] && scene.materials[k].name == m) mat_group[k] = g, found = true;
        if (!found && m == "sky" && has_sky) sky_ = g, found = true;
        if (!found && m == "sun" && has_sun) sun_ = g, found = true;
        if (!found)
          throw std::invalid_argument("'" + m +
                                      "' is no emitting mesh or material of the scene, nor a sky or sun it has");
      }
    }
    bool other = false;
    for (size_t t = 0; t < scene.triangles.size(); ++t) {
      const Triangle& T = scene.triangles[t];
      if (!emits(scene, T)) continue;
      tri_group_[t] = mesh_group[T.mesh] != kNone ? mesh_group[T.mesh] : mat_group[T.material];
      other = other || tri_group_[t] == kNone;
    }
    // A mesh claimed by name keeps its triangles whatever their material claims; the rest go to `other`.
    const uint16_t rest =
        other || (has_sky && sky_ == kNone) || (has_sun && sun_ == kNone) ? add_group("other") : kNone;
    for (uint16_t& g : tri_group_)
      if (g == kNone && rest != kNone) g = rest;
    for (size_t t = 0; t < scene.triangles.size(); ++t)
      if (!emits(scene, scene.triangles[t])) tri_group_[t] = kNone;
    if (has_sky && sky_ == kNone) sky_ = rest;
    if (has_sun && sun_ == kNone) sun_ = rest;
  }
  if (names_.empty()) throw std::invalid_argument("the scene has no light to group");
  // A group whose members a mesh claimed by name for another group holds no light.
  std::vector<uint8_t> lit(names_.size(), 0);
  for (const uint16_t g : tri_group_)
    if (g != kNone) lit[g] = 1;
  if (sky_ != kNone) lit[sky_] = 1;
  if (sun_ != kNone) lit[sun_] = 1;
  for (size_t g = 0; g < names_.size(); ++g)
    if (!lit[g])
      throw std::invalid_argument("the group '" + names_[g] +
                                  "' holds no light: the meshes named in other groups take all of it");
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    if (tri_group_[t] == kNone) continue;
    const Triangle& T = scene.triangles[t];
    const std::array<uint32_t, 3> s{T.mesh, T.material, tri_group_[t]};
    if (std::find(surfaces_.begin(), surfaces_.end(), s) == surfaces_.end()) surfaces_.push_back(s);
  }
}

uint16_t LightGroups::of_surface(uint32_t mesh, uint32_t material) const {
  for (const auto& s : surfaces_)
    if (s[0] == mesh && s[1] == material) return uint16_t(s[2]);
  return kNone;
}

}  // namespace tpde
