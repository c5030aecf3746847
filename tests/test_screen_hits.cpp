// The crossings' bookkeeping of one screen of TP_LANES rays (kernels/estimate_vertex.h,
// tp_screen_hits) runs its tests on all lanes at once: the crease's sector (tp_sector8), the
// origin plane's orientation and whether it cuts the free region. These tests hold it to the
// plain per-crossing scalar forms: the same sectors, the same kept crossings, the same
// corrections and the same sums, bit for bit, on both sides of clipped and whole discs.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "common/vec.h"
#include "disc_math.h"
#include "estimate/disc_clip.h"
#include "estimate_vertex.h"
#include "test_util.h"

using namespace tpde;
using namespace tpde::dev;

namespace {

using test::random_unit;

tp_f8 load_lanes(const float* p) { return tp_load8(p, 0u); }

}  // namespace

TEST(ScreenHits, MaskIsTheInverseOfBits) {
  for (uint b = 0; b < 256u; ++b) {
    const tp_i8 m = tp_mask8(b);
    ASSERT_EQ(tp_bits8(m), b);
    for (int k = 0; k < TP_LANES; ++k) ASSERT_EQ(tp_lane8(m, k), (b >> k & 1u) ? -1 : 0) << b << " lane " << k;
  }
}

// Every lane of tp_sector8 is tp_sector of its point: random points over many scales, the axes,
// the diagonals (where the diamond angle's branches meet), signed zeros and denormals; lanes
// outside the mask get 0 even when they hold NaN or infinities.
TEST(ScreenHits, VectorSectorsAreTheScalarSectors) {
  std::mt19937 g(5);
  std::uniform_real_distribution<float> U(-1.f, 1.f), E(-30.f, 30.f);
  std::vector<float> us, vs;
  const float specials[] = {0.f, -0.f, 1.f, -1.f, 1e-40f, -1e-40f, 3.5f, -3.5f};
  for (float a : specials)
    for (float b : specials) us.push_back(a), vs.push_back(b);
  for (float x : {1.f, 0.37f, 1e-20f, 7e15f})
    for (int su = -1; su <= 1; su += 2)
      for (int sv = -1; sv <= 1; sv += 2) us.push_back(su * x), vs.push_back(sv * x);  // the diagonals
  for (int it = 0; it < 40000; ++it) {
    const float s = std::pow(10.f, E(g) / 10.f);
    us.push_back(U(g) * s), vs.push_back(U(g) * s);
  }
  while (us.size() % TP_LANES) us.push_back(0.5f), vs.push_back(-0.25f);
  const float junk[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()};
  for (size_t i = 0; i < us.size(); i += TP_LANES) {
    const uint lanes = uint(g()) & 0xFFu;
    float pu[TP_LANES], pv[TP_LANES];
    for (int k = 0; k < TP_LANES; ++k) {
      const bool on = lanes >> k & 1u;
      pu[k] = on ? us[i + k] : junk[k & 1];
      pv[k] = on ? vs[i + k] : junk[(k >> 1) & 1];
    }
    const tp_i8 got = tp_sector8(load_lanes(pu), load_lanes(pv), tp_mask8(lanes));
    for (int k = 0; k < TP_LANES; ++k) {
      const int want = (lanes >> k & 1u) ? tp_sector(pu[k], pv[k]) : 0;
      ASSERT_EQ(tp_lane8(got, k), want) << "point (" << pu[k] << ", " << pv[k] << ")";
    }
  }
}

namespace {

// The plain per-crossing form of tp_screen_hits: each crossing of the screen in ray order,
// its side's sector test, then the boundary correction's factor from tp_boundary_factor.
// `unreached` counts the crossings whose factor is 0 (the centre behind their origin plane).
void screen_hits_one_by_one(TpVertexState* s, uint bits, const TpCrossings8* x, uint i, const TpRays* rays,
                            const TpSectors* sec, uint flags, uint channels, uint* unreached) {
  for (int k = 0; k < TP_LANES; ++k) {
    if (!(bits >> k & 1u)) continue;
    TpSide* d = (x->back >> k & 1u) ? &s->back : &s->front;
    const float3 q = tp_make3(tp_flane8(x->qx, k), tp_flane8(x->qy, k), tp_flane8(x->qz, k));
    const float3 oc = tp_make3(tp_flane8(x->ocx, k), tp_flane8(x->ocy, k), tp_flane8(x->ocz, k));
    const float qu = tp_dot(q, s->u), qv = tp_dot(q, s->v);
    if (d->clip != TP_NO_CLIP) {
      const float rho = sec->radii[d->clip + uint(tp_sector(qu, qv))];
      if (!(tp_dot(q, q) < rho * rho)) continue;
    }
    float f = 1.f;
    if (flags & TP_BOUNDARY_FIX) {
      const uint j = i + uint(k), ot = rays->origin[j];
      const float4 n4 = ot == TP_NO_TRI ? tp_make4(0, 0, 0, 0) : rays->tri_n[ot];
      float3 no = tp_make3(n4.x, n4.y, n4.z);
      if (no.x * rays->dx[j] + no.y * rays->dy[j] + no.z * rays->dz[j] < 0.f) no = tp_make3(-no.x, -no.y, -no.z);
      const float b = tp_boundary_factor(s->n, s->u, s->v, d->clip, d->rmax, d->area, oc, no, s->r, s->eps, sec);
      if (b >= 0.f) {
        f = b;
        ++d->corrected;
      }
      if (!(f > 0.f)) {
        ++*unreached;
        continue;
      }
    }
    tp_side_add(d, f, qu, qv, i + uint(k), s->r, rays, channels, (flags & TP_DIRECTIONS) != 0u);
  }
}

bool same_side(const TpSide& a, const TpSide& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct Counts {
  uint hits = 0, corrected = 0, dropped = 0, unreached = 0;
};

struct Case {
  bool front_clip = true, back_clip = true, two_sided = true;
  uint flags = TP_BOUNDARY_FIX | TP_CONCAVE_FIX, channels = 3;
};

// A disc (clipped and two-sided as the case says) and rays that cross it from both sides, some
// outside its free region, with origins close enough that their planes often cut it, some from a
// distant light (no origin plane); the last screen is partial and the padding lanes past it hold
// NaNs and an origin triangle far out of range. Screens summed both ways must agree bit for bit.
Counts compare_on_random_rays(uint seed, Case cs) {
  const bool front_clip = cs.front_clip, back_clip = cs.back_clip;
  const uint channels = cs.channels;
  std::mt19937 g(seed);
  std::uniform_real_distribution<float> U(-1.f, 1.f), P(0.f, 1.f);
  const float r = 0.5f;
  const float3 c{0.1f, 0.2f, -0.3f}, n = random_unit(g);
  float3 u, v;
  tp_basis(n, &u, &v);
  std::vector<float> radii(2 * TP_SECTORS);
  for (float& x : radii) x = r * (0.2f + 1.0f * P(g));
  const std::vector<float4> dirs = sector_directions();
  const TpSectors sec{radii.data(), dirs.data()};
  std::vector<float4> tri_n(16);
  for (float4& t : tri_n) {
    const float3 m = random_unit(g);
    t = float4{m.x, m.y, m.z, 0.f};
  }
  const uint rays_n = 8 * 400 + 5, pad = TP_LANES;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> ox(rays_n + pad, nan), oy(rays_n + pad, nan), oz(rays_n + pad, nan), dx(rays_n + pad, nan),
      dy(rays_n + pad, nan), dz(rays_n + pad, nan), t1(rays_n + pad, nan), w((rays_n + pad) * channels, nan);
  std::vector<uint> mesh(rays_n + pad, 7u), origin(rays_n + pad, 0xDEADBEEFu);
  for (uint j = 0; j < rays_n; ++j) {
    const float side = P(g) < 0.5f ? 1.f : -1.f, a = 1.3f * r * std::sqrt(P(g)), phi = 6.2831853f * P(g);
    const float3 target = c + u * (a * std::cos(phi)) + v * (a * std::sin(phi));
    const float3 o = target + n * (side * r * (0.02f + 0.6f * P(g))) + float3{U(g), U(g), U(g)} * (0.7f * r);
    const float3 d = normalize(target - o);
    ox[j] = o.x, oy[j] = o.y, oz[j] = o.z, dx[j] = d.x, dy[j] = d.y, dz[j] = d.z;
    t1[j] = 4.f * r;
    origin[j] = P(g) < 0.25f ? TP_NO_TRI : uint(g() % tri_n.size());
    for (uint k = 0; k < channels; ++k) w[j * channels + k] = 0.1f + P(g);
  }
  TpRays rays{nullptr,   nullptr,   ox.data(),   oy.data(),     oz.data(),    dx.data(), dy.data(), dz.data(),
              t1.data(), t1.data(), mesh.data(), origin.data(), tri_n.data(), w.data(),  nullptr};
  const uint4 side{front_clip ? 0u : TP_NO_CLIP, back_clip ? uint(TP_SECTORS) : TP_NO_CLIP, std::bit_cast<uint>(0.7f),
                   cs.two_sided ? TP_TWO_SIDED : 0u};
  const float4 pos{c.x, c.y, c.z, std::bit_cast<float>(3u)}, nrm{n.x, n.y, n.z, 0.8f};
  TpVertexState a, b;
  tp_vertex_begin(&a, pos, nrm, side, r, &sec);
  tp_vertex_begin(&b, pos, nrm, side, r, &sec);
  const uint flags = cs.flags;
  Counts k;
  for (uint i = 0; i < rays_n; i += TP_LANES) {
    TpCrossings8 x;
    const uint bits = tp_screen8(&rays, i, rays_n, a.c, a.n, a.mesh, int(cs.two_sided), 1, r * r, a.eps, &x);
    if (!bits) continue;
    const uint before = a.front.hits + a.back.hits;
    tp_screen_hits(&a, bits, &x, i, &rays, &sec, flags, channels);
    screen_hits_one_by_one(&b, bits, &x, i, &rays, &sec, flags, channels, &k.unreached);
    k.dropped += uint(__builtin_popcount(bits)) - (a.front.hits + a.back.hits - before);
    EXPECT_TRUE(same_side(a.front, b.front)) << "front differs after screen " << i;
    EXPECT_TRUE(same_side(a.back, b.back)) << "back differs after screen " << i;
  }
  k.hits = a.front.hits + a.back.hits;
  k.corrected = a.front.corrected + a.back.corrected;
  EXPECT_GT(a.front.hits, 100u);
  if (cs.two_sided)
    EXPECT_GT(a.back.hits, 100u);
  else
    EXPECT_EQ(a.back.hits, 0u);
  return k;
}

}  // namespace

TEST(ScreenHits, SumsAreThoseOfOneCrossingAtATime) {
  for (uint seed = 1; seed <= 4; ++seed) {
    const Counts both = compare_on_random_rays(seed, Case{});
    EXPECT_GT(both.dropped, 100u) << "the crease dropped too few crossings to test it";
    EXPECT_GT(both.corrected, 100u) << "too few origin planes cut the disc to test the correction";
    compare_on_random_rays(seed + 10, Case{true, false});
    compare_on_random_rays(seed + 20, Case{false, true});
    const Counts whole =
        compare_on_random_rays(seed + 30, Case{false, false, true, TP_BOUNDARY_FIX | TP_CONCAVE_FIX, 1});
    EXPECT_EQ(whole.dropped, whole.unreached) << "a whole disc drops only crossings its centre cannot see";
    EXPECT_GT(whole.unreached, 10u);
    EXPECT_GT(whole.corrected, 100u);
    const Counts plain = compare_on_random_rays(seed + 40, Case{true, true, true, TP_CONCAVE_FIX});
    EXPECT_EQ(plain.corrected, 0u);
    compare_on_random_rays(seed + 50, Case{true, true, false});  // one-sided: no back crossings
    compare_on_random_rays(seed + 60, Case{false, false, true, TP_BOUNDARY_FIX | TP_CONCAVE_FIX | TP_DIRECTIONS});
  }
}
