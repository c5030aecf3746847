// Contact lines in the sample mesh. Where another mesh's surface meets or crosses a face (a box
// standing on a floor, a wall through it, a chair's foot), the light jumps from lit to hidden; a triangle
// spanning both sides draws a bright or dark band at the contact whatever its vertices read. An
// edge crosses a contact where a ray along it, a hair off its surface (on either side), meets a
// face turned more than the crease angle from it strictly inside the edge: the edge is split
// there, so that new vertices lie on the contact line and no triangle keeps spanning it.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include <tpde/sample_mesh.h>
#include <tpde/scene.h>

#include "trace/embree_scene.h"

namespace tpde {

class ContactFinder {
 public:
  ContactFinder(const Scene& scene, float crease_degrees);
  // Where edge (a, b) of m (a < b) crosses a contact, as t of a + t (b - a), within [0.05, 0.95]
  // (nearer its ends it would make slivers); -1 where it crosses none.
  // Only faces of other scene meshes count: a real file's one-mesh building (Sibenik)
  // interpenetrates itself everywhere, and its own crossings doubled its vertices for no gain.
  float crossing(const SampleMesh& m, uint32_t a, uint32_t b) const { return crossing(m, a, b, nullptr); }
  // The same, with the unit normal of the face it crosses there.
  float crossing(const SampleMesh& m, uint32_t a, uint32_t b, float3* face_normal) const {
    return crossing_within(m, a, b, 0.05f, 0.95f, face_normal);
  }
  // Whether edge (a, b) crosses a contact anywhere but within a hundredth of its length of its
  // ends, where rays from a vertex on a contact line start at the contact's own face.
  bool crosses(const SampleMesh& m, uint32_t a, uint32_t b) const {
    return crossing_within(m, a, b, 0.01f, 0.99f, nullptr) >= 0.f;
  }
  // Whether the segment p -> q near vertex v, a hair off v's surface on either side, crosses a
  // face of another mesh turned more than the crease angle from v's normal.
  bool separates(const SampleMesh& m, uint32_t v, const float3& p, const float3& q) const;
  float hair() const { return hair_; }  // the offset off a surface, 1e-5 of the scene's radius
  // The first face of a mesh other than `own` that the segment from -> to meets head-on (not
  // grazing along it): its scene triangle and the point, or false.
  bool pierces(const float3& from, const float3& to, uint32_t own, uint32_t* tri, float3* at) const;
  // The scene triangles within r of p (a superset: EmbreeScene::faces_near), and a face's normal.
  void faces_near(const float3& p, float r, std::vector<uint32_t>& out) const { rtc_.faces_near(scene_, p, r, out); }
  const float3& face_normal(uint32_t t) const { return fn_[t]; }

 private:
  RTCRayHit first_hit(const float3& o, const float3& d, float tnear, float tfar) const;  // nearest hit, any face
  float crossing_within(const SampleMesh& m, uint32_t a, uint32_t b, float lo, float hi, float3* face_normal) const;
  const Scene& scene_;
  EmbreeScene rtc_;
  std::vector<float3> fn_;
  float cos_crease_, hair_;
};

// Splits the edges of m longer than min_edge at their contact crossings, `rounds` times (each
// round splits an edge once: a contact line that crosses a triangle twice, or several contacts
// along one edge, take more), then separates the sides of every vertex on a contact. Returns the
// vertices added, copies included (separate_sides).
size_t split_contacts(SampleMesh& m, const ContactFinder& f, float min_edge, int rounds);

// Vertices [first, m.size()) of m whose triangles lie on both sides of a contact (their fan,
// walked across the edges through the vertex, crosses a contact face near it) get a copy for
// each side but the first, its triangles moved to it, so that each side's vertex reads its own
// light (the floor outside a box lit, under it dark: one vertex would carry one value into
// both). Copies go at the end; with `parents` (the candidates' edge ends, last in it), each
// copy's are its original's, appended. Returns the copies made.
size_t separate_sides(SampleMesh& m, size_t first, std::vector<std::array<uint32_t, 2>>* parents,
                      const ContactFinder& f);

}  // namespace tpde
