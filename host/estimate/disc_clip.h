// The crease correction (beyond the paper): each disc is clipped to the free space around its
// vertex. Where another surface meets the vertex's surface at a crease (floor and wall, a
// corner, a block on the floor), part of the disc lies behind it and no photon can cross there,
// so the plain estimator, which divides by the whole disc, reads low. The free region is found
// by probing from the vertex, in the disc plane, along the mid-line of each of TP_SECTORS
// sectors: the first face hit from its front whose normal is more than the crease angle away
// from the disc's ends that sector. The region is star-shaped from the centre (everything in it
// is visible from the vertex), so it is exact for convex and concave edges alike. Crossings in
// the hidden part are not counted, and the sum is divided by the free area.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include <tpde/sample_mesh.h>
#include <tpde/types.h>

namespace tpde {

class Tracer;

// The free region of one side of every disc.
struct ClipSide {
  std::vector<float> area;       // per sample vertex: area of the free region
  std::vector<uint32_t> offset;  // per sample vertex: first of its TP_SECTORS radii, or TP_NO_CLIP
  // Per sample vertex: the local-linear fit's row (moment_fit.h), {0, 0, 0} for a whole disc or
  // one that keeps the plain estimate.
  std::vector<std::array<double, 3>> fit;
  size_t clipped = 0;  // vertices whose disc this side is clipped
  size_t fitted = 0;   // of those, the ones that take the fit
};

struct DiscClips {
  std::vector<float> radius;       // per sample vertex: the disc's radius (both sides)
  ClipSide front, back;            // back: whole discs except for two-sided vertices
  std::vector<uint8_t> two_sided;  // per sample vertex: 1 when its back side is estimated
  std::vector<float> radii;        // free radius per sector, for clipped sides
  size_t clipped() const { return front.clipped + back.clipped; }
};

// The angle of the boundary between sectors k - 1 and k, k in [0, TP_SECTORS] (tp_sector's
// diamond pseudo-angle 4k / TP_SECTORS mapped back to radians; TP_SECTORS gives 2 pi).
double sector_boundary_angle(int k);

// Per sector: (cos, sin) of its mid-line in the disc basis (tp_basis), its angular width, 0.
std::vector<float4> sector_directions();

// Whole discs on both sides of every vertex (the correction off), of radius r or radii[v] (one per
// vertex); two_sided per vertex, or empty for none.
DiscClips whole_discs(const SampleMesh& m, float r, std::vector<uint8_t> two_sided = {});
DiscClips whole_discs(const SampleMesh& m, std::vector<float> radii, std::vector<uint8_t> two_sided = {});
// The free regions: the front of every vertex, the back of the two-sided ones. A side is probed
// from a point a hair off the surface on that side, along the same sector mid-lines (so that one
// sector index serves both sides). With `only`, just those vertices of m (the new vertices of a
// refinement; their probes still see all of m's triangles around them, as a solve on m would):
// two_sided, radii and the result are then indexed by position in `only`. Each disc is probed to
// its own radius: r, or radii[k]. The probes start a hair off the surface, the plane tolerance of
// a disc of that radius, or of hair_radius when it is given (the discs then come out as those
// probed to hair_radius and cut to their radii: clamp_clips).
DiscClips compute_disc_clips(const Tracer& tracer, const SampleMesh& m, float r, float crease_degrees,
                             std::vector<uint8_t> two_sided = {}, const std::vector<uint32_t>* only = nullptr);
DiscClips compute_disc_clips(const Tracer& tracer, const SampleMesh& m, std::vector<float> radii, float crease_degrees,
                             std::vector<uint8_t> two_sided = {}, const std::vector<uint32_t>* only = nullptr,
                             float hair_radius = 0.f);

// The clips of `wide` (probed to radii no smaller than `radii`) cut to `radii` (per vertex): each
// sector's free radius clamped to the vertex's radius, which is what probing to that radius finds
// (the probes' start differs by the plane tolerance, 1e-3 of the radius); a side no sector of which
// stops short of it is a whole disc. With `only`, just those vertices of `wide`, by position in
// `only` (radii too).
DiscClips clamp_clips(const DiscClips& wide, const std::vector<float>& radii,
                      const std::vector<uint32_t>* only = nullptr);

// The clips of n vertices put together from parts, each the clips of its vertices `ids` (by
// position in ids), every vertex in exactly one part: what computing them all at once gives.
struct ClipPart {
  const DiscClips* clips;
  const std::vector<uint32_t>* ids;
};
DiscClips merge_clips(size_t n, const std::vector<ClipPart>& parts);

}  // namespace tpde
