// Light groups (--groups): which group each source of light belongs to, so that a solve keeps each
// group's irradiance beside the total and a saved result can be re-mixed (tpde-cl relight). A group
// is a set of emitting meshes or materials, the sky or the sun; every source is in exactly one, so
// the groups add up to the total.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <tpde/scene.h>

namespace tpde {

struct DistantLights;

class LightGroups {
 public:
  static constexpr uint16_t kNone = 0xFFFF;
  // From the --groups text: "emitters" (one group per emitting mesh, plus the sky and the sun),
  // "materials" (one per emitting material, plus the sky and the sun), or a list "A;B;..." where
  // each item is `sky`, `sun`, a mesh or material name, or `name=x,y` (meshes or materials x and
  // y). Sources the list leaves out go to a group `other`. Throws std::invalid_argument for an
  // item that names nothing, a name given twice, or a group left with no light. A name is kept as
  // its columns take it (group_property_name), made unique against the other groups' and the
  // total's columns, case aside (glTF's attributes are in capitals), by a suffix _2, _3, ...
  LightGroups(const Scene& scene, const DistantLights& lights, const std::string& spec);
  LightGroups() = default;

  size_t size() const { return names_.size(); }
  bool empty() const { return names_.empty(); }
  const std::vector<std::string>& names() const { return names_; }
  // The group of an emitting scene triangle (kNone for one that does not emit), the sky's, the sun's.
  uint16_t of_triangle(uint32_t tri) const { return tri < tri_group_.size() ? tri_group_[tri] : kNone; }
  uint16_t sky() const { return sky_; }
  uint16_t sun() const { return sun_; }
  // The group whose emission a surface of this mesh and material gives out (kNone: it emits none).
  uint16_t of_surface(uint32_t mesh, uint32_t material) const;

 private:
  std::vector<std::string> names_;
  std::vector<uint16_t> tri_group_;
  // Per (mesh, material) pair that emits, its group: the vertices' emission (of_surface).
  std::vector<std::array<uint32_t, 3>> surfaces_;
  uint16_t sky_ = kNone, sun_ = kNone;
};

// A group name as a PLY property or glTF attribute takes it: letters, digits and '_' (others become
// '_'), never empty.
std::string group_property_name(const std::string& name);

// The PLY properties of group `name` (its property name), in the order write_ply writes them:
// irradiance_NAME_r/g/b, back_irradiance_NAME_*, irradiance_stderr_NAME_*,
// back_irradiance_stderr_NAME_*, radiosity_NAME_*, back_radiosity_NAME_*.
std::vector<std::string> group_columns(const std::string& name);

}  // namespace tpde
