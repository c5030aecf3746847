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
#include <cstdint>
#include <vector>

#include <tpde/types.h>
#include <tpde/sample_mesh.h>

namespace tpde {

class Tracer;

struct DiscClips {
  std::vector<float> area;       // per sample vertex: area of the free region
  std::vector<uint32_t> offset;  // per sample vertex: first of its TP_SECTORS radii, or TP_NO_CLIP
  std::vector<float> radii;      // free radius per sector, for clipped vertices
  size_t clipped = 0;
};

// Per sector: (cos, sin) of its mid-line in the disc basis (tp_basis), its angular width, 0.
std::vector<float4> sector_directions();

// Whole discs for every vertex (the correction off).
DiscClips whole_discs(const SampleMesh& m, float r);
DiscClips compute_disc_clips(const Tracer& tracer, const SampleMesh& m, float r, float crease_degrees);

}  // namespace tpde
