// Free regions of the discs (crease correction), probed with Embree.
#include "estimate/disc_clip.h"

#include "trace/surface_start.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "common/huge_alloc.h"
#include "common/vec.h"
#include "disc_math.h"
#include "estimate/moment_fit.h"
#include "estimate_vertex.h"
#include "trace/tracer.h"

namespace tpde {
using namespace dev;
double sector_boundary_angle(int k) {
  const double p = 4.0 * k / TP_SECTORS;
  double x, y;
  if (p <= 1)
    x = 1 - p, y = p;
  else if (p <= 2)
    x = -(p - 1), y = 2 - p;
  else if (p <= 3)
    x = -(3 - p), y = -(p - 2);
  else
    x = p - 3, y = -(4 - p);
  double a = std::atan2(y, x);
  return a < 0 || (p >= 2 && a == 0) ? a + 2 * M_PI : a;
}

std::vector<float4> sector_directions() {
  std::vector<float4> out(TP_SECTORS);
  for (int k = 0; k < TP_SECTORS; ++k) {
    const double a0 = sector_boundary_angle(k), a1 = sector_boundary_angle(k + 1);
    double mid = 0.5 * (a0 + a1);
    out[k] = float4{float(std::cos(mid)), float(std::sin(mid)), float(a1 - a0), 0.f};
  }
  return out;
}

DiscClips whole_discs(const SampleMesh& m, float r, std::vector<uint8_t> two_sided) {
  return whole_discs(m, std::vector<float>(m.size(), r), std::move(two_sided));
}

DiscClips whole_discs(const SampleMesh& m, std::vector<float> radii, std::vector<uint8_t> two_sided) {
  DiscClips c;
  c.radius = std::move(radii);
  for (ClipSide* side : {&c.front, &c.back}) {
    side->area.resize(m.size());
    for (size_t v = 0; v < m.size(); ++v) side->area[v] = float(M_PI) * c.radius[v] * c.radius[v];
    side->offset.assign(m.size(), TP_NO_CLIP);
    side->fit.assign(m.size(), {0, 0, 0});
  }
  c.two_sided = two_sided.empty() ? std::vector<uint8_t>(m.size(), 0) : std::move(two_sided);
  return c;
}

namespace {

// Sample vertices sorted by position (`order`) and the runs of equal positions in that order.
std::vector<std::pair<size_t, size_t>> same_position_groups(const SampleMesh& m, std::vector<uint32_t>& order) {
  auto key = [&](uint32_t v) {
    return std::array<uint32_t, 3>{std::bit_cast<uint32_t>(m.pos[v].x), std::bit_cast<uint32_t>(m.pos[v].y),
                                   std::bit_cast<uint32_t>(m.pos[v].z)};
  };
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(),
            [&](uint32_t a, uint32_t b) { return key(a) < key(b) || (key(a) == key(b) && a < b); });
  std::vector<std::pair<size_t, size_t>> groups;
  for (size_t i = 0; i < order.size();) {
    size_t j = i + 1;
    while (j < order.size() && key(order[j]) == key(order[i])) ++j;
    groups.emplace_back(i, j);
    i = j;
  }
  return groups;
}

// The free radius of every sector of one side (`n` the side's normal, u and w the disc basis of
// the vertex), or an empty vector when nothing clips that side.
std::vector<float> probe_side(const Tracer& tracer, const std::vector<float3>& face_n,
                              const std::vector<uint32_t>& near, float3 p, float3 n, bool front, float3 inward,
                              float3 u, float3 w, float r, float hair_r, float cos_crease,
                              const std::vector<float4>& dirs) {
  // The hair is the plane tolerance of a disc of radius hair_r, 1e-3 hair_r or the rounding of the
  // vertex's coordinates if larger (an offset below that would be lost).
  const float3 o = surface_start(tracer.scene(), face_n, near, p, n, front, inward,
                                 tp_plane_tolerance(1e-3f * hair_r, p), cos_crease);
  std::vector<float> rho(TP_SECTORS);
  float3 d[TP_SECTORS];
  for (int k = 0; k < TP_SECTORS; ++k) d[k] = normalize(u * dirs[k].x + w * dirs[k].y);
  tracer.probe_blockers(o, d, TP_SECTORS, r, n, cos_crease, rho.data());
  bool clipped = false;
  for (int k = 0; k < TP_SECTORS; ++k) clipped |= rho[k] < r;
  if (!clipped) {
    rho.clear();
    return rho;
  }
  // A sector's wedge reaches its mid-line's free radius at its edges too, where a wall met
  // obliquely is nearer: the edges are probed as well and the nearest kept (a floor vertex just
  // inside a box's foot read the floor outside through the wedges at the foot's corner).
  static const std::vector<float2> edges = [] {
    std::vector<float2> e(TP_SECTORS);
    for (int k = 0; k < TP_SECTORS; ++k) {
      const double a = sector_boundary_angle(k);
      e[size_t(k)] = float2{float(std::cos(a)), float(std::sin(a))};
    }
    return e;
  }();
  float rho_edge[TP_SECTORS];
  for (int k = 0; k < TP_SECTORS; ++k) d[k] = normalize(u * edges[size_t(k)].x + w * edges[size_t(k)].y);
  tracer.probe_blockers(o, d, TP_SECTORS, r, n, cos_crease, rho_edge);
  for (int k = 0; k < TP_SECTORS; ++k) rho[k] = std::min({rho[k], rho_edge[k], rho_edge[(k + 1) % TP_SECTORS]});
  return rho;
}

float free_area(const std::vector<float>& rho, const std::vector<float4>& dirs, float r) {
  double area = 0;
  for (int k = 0; k < TP_SECTORS; ++k) area += 0.5 * double(rho[k]) * rho[k] * dirs[k].z;
  // A side whose free region is under a sixteenth of its disc sits in a crevice (the back of a
  // shell where it meets another mesh): its few crossings are divided by that sixteenth, so a
  // stray one weighs at most 16 times a whole disc's (divided by the sliver, the Mori knob's shell
  // read 20 times the brightest the light can give). An enclosed side reads E = 0.
  return float(std::max(area, M_PI * double(r) * r / 16.0));
}

// The clipped sides of c's n vertices into their fields and c.radii, in vertex order (front, then
// back): side 0 (front) or 1 (back) of vertex k is clipped where clipped(k, side), and
// fill(k, side, rho) writes its TP_SECTORS free radii to rho. The offsets come from a prefix sum
// over the clipped sides, so the sides are filled in parallel (their fits and areas are a
// vertex's own) with the same result as in order.
template <class Clipped, class Fill>
void add_sides(DiscClips& c, size_t n, const std::vector<float4>& dirs, Clipped clipped, Fill fill) {
  ClipSide* sides[2] = {&c.front, &c.back};
  std::vector<uint32_t> first(n + 1, 0);  // the clipped sides before vertex k
  std::vector<uint8_t> which(n, 0);       // bit s: side s of vertex k is clipped
  tbb::parallel_for(size_t(0), n, [&](size_t k) { which[k] = uint8_t(clipped(k, 0) | clipped(k, 1) << 1); });
  for (size_t k = 0; k < n; ++k) first[k + 1] = first[k] + std::popcount(unsigned(which[k]));
  if (uint64_t(first[n]) * TP_SECTORS >= TP_NO_CLIP) throw std::length_error("too many clipped discs");
  assign_huge(c.radii, size_t(first[n]) * TP_SECTORS);
  tbb::parallel_for(size_t(0), n, [&](size_t k) {
    uint32_t at = first[k];
    for (int s = 0; s < 2; ++s) {
      if (!(which[k] >> s & 1)) continue;
      ClipSide& side = *sides[s];
      const auto rho = c.radii.begin() + ptrdiff_t(at) * TP_SECTORS;
      fill(k, s, &*rho);
      const std::vector<float> row(rho, rho + TP_SECTORS);
      side.area[k] = free_area(row, dirs, c.radius[k]);
      side.offset[k] = at * TP_SECTORS;
      side.fit[k] = moment_fit_row(row, c.radius[k]);
      ++at;
    }
  });
  for (int s = 0; s < 2; ++s)
    for (size_t k = 0; k < n; ++k) {
      sides[s]->clipped += which[k] >> s & 1;
      sides[s]->fitted += sides[s]->fit[k][0] > 0;
    }
}

}  // namespace

DiscClips clamp_clips(const DiscClips& wide, const std::vector<float>& radii, const std::vector<uint32_t>* only) {
  const size_t n = radii.size();
  assert(!only || only->size() == n);
  auto vertex = [&](size_t k) { return only ? (*only)[k] : k; };
  SampleMesh count;
  count.pos.resize(n);
  std::vector<uint8_t> two_sided(n);
  for (size_t k = 0; k < n; ++k) two_sided[k] = wide.two_sided[vertex(k)];
  DiscClips c = whole_discs(count, radii, std::move(two_sided));
  const ClipSide* from[2] = {&wide.front, &wide.back};
  add_sides(
      c, n, sector_directions(),
      [&](size_t k, int s) {
        const uint32_t off = from[s]->offset[vertex(k)];
        if (off == TP_NO_CLIP) return false;
        for (int j = 0; j < TP_SECTORS; ++j)
          if (wide.radii[off + j] < radii[k]) return true;
        return false;
      },
      [&](size_t k, int s, float* rho) {
        const uint32_t off = from[s]->offset[vertex(k)];
        for (int j = 0; j < TP_SECTORS; ++j) rho[j] = std::min(wide.radii[off + j], radii[k]);
      });
  return c;
}

DiscClips merge_clips(size_t n, const std::vector<ClipPart>& parts) {
  std::vector<uint32_t> part_of(n, UINT32_MAX), at(n, 0);
  for (size_t p = 0; p < parts.size(); ++p)
    for (size_t k = 0; k < parts[p].ids->size(); ++k) {
      const uint32_t v = (*parts[p].ids)[k];
      if (v >= n || part_of[v] != UINT32_MAX) throw std::logic_error("merge_clips: a vertex in no part or in two");
      part_of[v] = uint32_t(p), at[v] = uint32_t(k);
    }
  std::vector<float> radius(n);
  std::vector<uint8_t> two_sided(n);
  for (size_t v = 0; v < n; ++v) {
    if (part_of[v] == UINT32_MAX) throw std::logic_error("merge_clips: a vertex in no part or in two");
    radius[v] = parts[part_of[v]].clips->radius[at[v]];
    two_sided[v] = parts[part_of[v]].clips->two_sided[at[v]];
  }
  SampleMesh count;
  count.pos.resize(n);
  DiscClips c = whole_discs(count, std::move(radius), std::move(two_sided));
  auto side = [&](size_t v, int s) -> const ClipSide& {
    const DiscClips& from = *parts[part_of[v]].clips;
    return s == 0 ? from.front : from.back;
  };
  add_sides(
      c, n, sector_directions(), [&](size_t v, int s) { return side(v, s).offset[at[v]] != TP_NO_CLIP; },
      [&](size_t v, int s, float* rho) {
        std::copy_n(parts[part_of[v]].clips->radii.begin() + side(v, s).offset[at[v]], TP_SECTORS, rho);
      });
  return c;
}

DiscClips compute_disc_clips(const Tracer& tracer, const SampleMesh& m, float r, float crease_degrees,
                             std::vector<uint8_t> two_sided, const std::vector<uint32_t>* only) {
  return compute_disc_clips(tracer, m, std::vector<float>(only ? only->size() : m.size(), r), crease_degrees,
                            std::move(two_sided), only);
}

DiscClips compute_disc_clips(const Tracer& tracer, const SampleMesh& m, std::vector<float> radii, float crease_degrees,
                             std::vector<uint8_t> two_sided, const std::vector<uint32_t>* only, float hair_radius) {
  // The vertices probed (all, or `only`), by position k in the result.
  const size_t n = only ? only->size() : m.size();
  auto vertex = [&](size_t k) { return only ? (*only)[k] : uint32_t(k); };
  DiscClips c;
  {
    SampleMesh count;
    count.pos.resize(n);
    c = whole_discs(count, std::move(radii), std::move(two_sided));
  }
  const std::vector<float4> dirs = sector_directions();
  const float cos_crease = std::cos(crease_degrees * float(M_PI) / 180.f);
  auto hair = [&](size_t k) { return hair_radius > 0.f ? hair_radius : c.radius[k]; };
  std::vector<std::vector<float>> front(n), back(n);
  const std::vector<float3> inward =
      inward_directions(m, only && !only->empty() ? *std::min_element(only->begin(), only->end()) : 0);
  // Sample vertices that share a position (one per normal at a crease or a cone's tip: thousands at
  // the apex of a finely divided cone) share the query for the faces around it.
  SampleMesh probed;
  probed.pos.resize(n);
  for (size_t k = 0; k < n; ++k) probed.pos[k] = m.pos[vertex(k)];
  std::vector<uint32_t> by_position(n);
  const std::vector<std::pair<size_t, size_t>> groups = same_position_groups(probed, by_position);
  std::vector<std::vector<uint32_t>> near(groups.size());
  std::vector<uint32_t> group_of(n);
  tbb::parallel_for(size_t(0), groups.size(), [&](size_t gi) {
    const float3 p = probed.pos[by_position[groups[gi].first]];
    float r = 0.f;  // the largest radius of the group: its hair is the widest
    for (size_t k = groups[gi].first; k < groups[gi].second; ++k) r = std::max(r, hair(by_position[k]));
    tracer.faces_near(p, 4 * tp_plane_tolerance(1e-3f * r, p), near[gi]);
    for (size_t k = groups[gi].first; k < groups[gi].second; ++k) group_of[by_position[k]] = uint32_t(gi);
  });
  const std::vector<float3> face_n = tracer.scene().face_normals();
  tbb::parallel_for(size_t(0), n, [&](size_t k) {
    const uint32_t v = vertex(k);
    const float3 nrm = m.nrm[v];
    float3 u, w;
    tp_basis(nrm, &u, &w);
    const std::vector<uint32_t>& nv = near[group_of[k]];
    const float r = c.radius[k];
    front[k] = probe_side(tracer, face_n, nv, m.pos[v], nrm, true, inward[v], u, w, r, hair(k), cos_crease, dirs);
    if (c.two_sided[k])
      back[k] =
          probe_side(tracer, face_n, nv, m.pos[v], nrm * -1.f, false, inward[v], u, w, r, hair(k), cos_crease, dirs);
  });
  const std::vector<std::vector<float>>* probed_sides[2] = {&front, &back};
  add_sides(
      c, n, dirs, [&](size_t k, int s) { return !(*probed_sides[s])[k].empty(); },
      [&](size_t k, int s, float* rho) { std::copy_n((*probed_sides[s])[k].begin(), TP_SECTORS, rho); });
  return c;
}

}  // namespace tpde
