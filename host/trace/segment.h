// The record of one straight photon-path segment, as traced (paper 3.3): 52 bytes.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "common/huge_alloc.h"

namespace tpde {

constexpr float kNoHit = 1e30f;  // t1/t2 of a segment that leaves the scene
constexpr uint32_t kNoMesh = 0xFFFFFFFFu;
constexpr uint32_t kNoTri = 0xFFFFFFFFu;  // origin_tri of a segment from a distant light (no origin plane)

struct Segment {
  float o[3];           // origin (relative to the scene centre)
  float d[3];           // unit direction
  float t1;             // distance to the first surface hit, or kNoHit
  float t2;             // distance to the second surface along the same line, or kNoHit
  float w[3];           // RGB power carried, in units of the scene's luminance power (Tracer::power_scale())
  uint32_t origin_tri;  // scene triangle the segment leaves (its mesh follows from it), or kNoTri
  uint32_t hit_mesh;    // mesh of the first hit, or kNoMesh
};
static_assert(sizeof(Segment) == 52, "the segment record is part of the reported memory figures");

// A pass's segments: hundreds of MiB, so on transparent huge pages (huge_alloc.h).
using Segments = std::vector<Segment, HugeAlloc<Segment>>;
// Segments read, not stored: a pass's, or one light group's range of them.
using SegmentSpan = std::span<const Segment>;

}  // namespace tpde
