// The pilot's representative vertices (pilot_reps.h): a hash grid of cells `spacing` wide holds
// the representatives chosen so far; each vertex looks through the 27 cells around its own.
#include "solve/pilot_reps.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>

#include "common/vec.h"

namespace tpde {

namespace {

// The representatives so far by cell and scene mesh: an open-addressing table from a (cell,
// mesh) pair to the last representative of that mesh placed in the cell, each representative
// linking to the one placed before it; with their positions and normals side by side. Keyed by
// the mesh too, because keyed by cell alone the greedy choice would test every representative in
// a cell, on a fine mesh mostly ones of other meshes.
class RepGrid {
 public:
  explicit RepGrid(size_t expected) { rehash(std::bit_ceil(std::max<size_t>(1024, 2 * expected))); }
  // The last representative placed in the cell, or kNone; then next(k) for the one before.
  uint32_t first(uint64_t key, uint32_t mesh) const {
    for (size_t i = slot_of(key, mesh);; i = (i + 1) & mask_)
      if (head_[i] == kNone || (key_[i] == key && mesh_[i] == mesh)) return head_[i];
  }
  uint32_t next(uint32_t k) const { return next_[k]; }
  void place(uint64_t key, uint32_t mesh, uint32_t k) {  // k: the next representative's position
    if (2 * (used_ + 1) > head_.size()) rehash(2 * head_.size());
    size_t i = slot_of(key, mesh);
    while (head_[i] != kNone && !(key_[i] == key && mesh_[i] == mesh)) i = (i + 1) & mask_;
    used_ += head_[i] == kNone;
    next_.push_back(head_[i]);
    key_[i] = key, mesh_[i] = mesh, head_[i] = k;
  }
  static constexpr uint32_t kNone = UINT32_MAX;

 private:
  size_t slot_of(uint64_t key, uint32_t mesh) const {
    return size_t(((key ^ uint64_t(mesh) * 0xC2B2AE3D27D4EB4Full) * 0x9E3779B97F4A7C15ull) >> shift_) & mask_;
  }
  void rehash(size_t size) {
    std::vector<uint64_t> keys(size);
    std::vector<uint32_t> meshes(size), heads(size, kNone);
    keys.swap(key_), meshes.swap(mesh_), heads.swap(head_);
    mask_ = size - 1;
    shift_ = 64 - std::countr_zero(size);
    for (size_t j = 0; j < keys.size(); ++j)
      if (heads[j] != kNone) {
        size_t i = slot_of(keys[j], meshes[j]);
        while (head_[i] != kNone) i = (i + 1) & mask_;
        key_[i] = keys[j], mesh_[i] = meshes[j], head_[i] = heads[j];
      }
  }
  std::vector<uint64_t> key_;
  std::vector<uint32_t> mesh_, head_, next_;
  size_t mask_ = 0, used_ = 0;
  int shift_ = 0;
};

}  // namespace

PilotReps choose_pilot_reps(const SampleMesh& m, float spacing, float cos_tilt) {
  const size_t n = m.size();
  PilotReps p;
  p.of.resize(n);
  if (!(spacing > 0.f)) {
    p.ids.resize(n);
    std::iota(p.ids.begin(), p.ids.end(), 0u);
    std::iota(p.of.begin(), p.of.end(), 0u);
    return p;
  }
  auto cell_of = [&](float x) { return int64_t(std::floor(double(x) / double(spacing))); };
  // 21 bits per axis: cells further out than 2^20 from the origin share keys, which only costs
  // a few more distance tests.
  auto key = [](int64_t x, int64_t y, int64_t z) {
    return uint64_t(x & 0x1FFFFF) | uint64_t(y & 0x1FFFFF) << 21 | uint64_t(z & 0x1FFFFF) << 42;
  };
  RepGrid grid(n / 4);
  std::vector<float3> rep_pos, rep_nrm;  // of representative k, at hand
  const float s2 = spacing * spacing;
  for (size_t v = 0; v < n; ++v) {
    const float3 x = m.pos[v], nv = m.nrm[v];
    const uint32_t mv = m.mesh[v];
    const int64_t cx = cell_of(x.x), cy = cell_of(x.y), cz = cell_of(x.z);
    uint32_t best = UINT32_MAX;
    float best_d2 = s2;
    for (int64_t dz = -1; dz <= 1; ++dz)
      for (int64_t dy = -1; dy <= 1; ++dy)
        for (int64_t dx = -1; dx <= 1; ++dx)
          for (uint32_t k = grid.first(key(cx + dx, cy + dy, cz + dz), mv); k != RepGrid::kNone; k = grid.next(k)) {
            if (dot(rep_nrm[k], nv) < cos_tilt) continue;
            const float3 d = rep_pos[k] - x;
            const float d2 = dot(d, d);
            if (d2 < best_d2 || (d2 == best_d2 && best != UINT32_MAX && k < best)) best = k, best_d2 = d2;
          }
    if (best == UINT32_MAX) {
      best = uint32_t(p.ids.size());
      p.ids.push_back(uint32_t(v));
      rep_pos.push_back(x), rep_nrm.push_back(nv);
      grid.place(key(cx, cy, cz), mv, best);
    }
    p.of[v] = best;
  }
  return p;
}

}  // namespace tpde
