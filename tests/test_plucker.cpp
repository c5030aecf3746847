// The Plücker pre-test on TP_LANES rays at once (kernels/estimate_vertex.h, tp_plucker8), held to
// the scalar pre-test of disc_math.h lane by lane, and to the exact screen it guards: a ray that
// tp_screen8 counts must pass it, over radii, distances and angles far beyond the solve's, or
// --pretest plucker would change a result.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "common/vec.h"
#include "disc_math.h"
#include "estimate_vertex.h"
#include "test_util.h"

using namespace tpde;
using namespace tpde::dev;

namespace {

using test::random_unit;

// Rays near a disc of radius r at c (normal n): aimed within 3 r of its centre from 10^-2 to
// 10^4 radii away, a third of them grazing (within 10^-3 to 10^-1 of the plane), and 5 past a
// whole number of screens, the padding lanes NaN.
struct RayArrays {
  std::vector<float> ox, oy, oz, dx, dy, dz, t1;
  std::vector<uint> mesh, origin;
  std::vector<float4> tri_n{float4{0, 0, 1, 0}};
  std::vector<float> w;
  uint count = 0;
  TpRays rays() const {
    return TpRays{nullptr,   nullptr,   ox.data(),   oy.data(),     oz.data(),    dx.data(), dy.data(), dz.data(),
                  t1.data(), t1.data(), mesh.data(), origin.data(), tri_n.data(), w.data(),  nullptr};
  }
};

RayArrays rays_near(std::mt19937& g, float3 c, float3 n, float r, uint count) {
  std::uniform_real_distribution<float> P(0.f, 1.f);
  float3 u, v;
  tp_basis(n, &u, &v);
  RayArrays a;
  a.count = count;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (auto* x : {&a.ox, &a.oy, &a.oz, &a.dx, &a.dy, &a.dz, &a.t1}) x->assign(count + TP_LANES, nan);
  a.mesh.assign(count + TP_LANES, 7u), a.origin.assign(count + TP_LANES, TP_NO_TRI);
  a.w.assign(count + TP_LANES, 1.f);
  for (uint j = 0; j < count; ++j) {
    const float s = 3.f * r * std::sqrt(P(g)), phi = 6.2831853f * P(g);
    const float3 target = c + u * (s * std::cos(phi)) + v * (s * std::sin(phi));
    float3 d = random_unit(g);
    if (j % 3 == 0) {  // grazing: within 1e-3 to 1e-1 of the disc plane
      const float tilt = std::pow(10.f, -3.f + 2.f * P(g));
      d = normalize(d - n * dot(d, n) + n * (tilt * (P(g) < 0.5f ? 1.f : -1.f)));
    }
    const float dist = r * std::pow(10.f, -2.f + 6.f * P(g));
    const float3 o = target - d * dist;
    a.ox[j] = o.x, a.oy[j] = o.y, a.oz[j] = o.z, a.dx[j] = d.x, a.dy[j] = d.y, a.dz[j] = d.z;
    a.t1[j] = 2.f * dist;
  }
  return a;
}

}  // namespace

TEST(Plucker, VectorPretestIsTheScalarPretest) {
  std::mt19937 g(3);
  for (int disc = 0; disc < 40; ++disc) {
    const float r = std::pow(10.f, -3.f + 5.f * std::uniform_real_distribution<float>(0.f, 1.f)(g));
    const float3 c = random_unit(g) * (10.f * r), n = random_unit(g);
    const RayArrays a = rays_near(g, c, n, r, 8 * 200 + 5);
    const TpRays rays = a.rays();
    const TpDiscTriangle t = tp_disc_triangle(n, r);
    uint passed = 0;
    for (uint i = 0; i < a.count; i += TP_LANES) {
      const uint bits = tp_plucker8(&rays, i, a.count, c, &t);
      for (uint k = 0; k < TP_LANES; ++k) {
        const uint j = i + k;
        const bool want = j < a.count && tp_plucker_pretest(&t, float3{a.ox[j] - c.x, a.oy[j] - c.y, a.oz[j] - c.z},
                                                            float3{a.dx[j], a.dy[j], a.dz[j]});
        ASSERT_EQ(bool(bits >> k & 1u), want) << "disc " << disc << " ray " << j;
        passed += want;
      }
    }
    EXPECT_GT(passed, 200u) << "disc " << disc << ": too few rays pass to test the agreement";
  }
}

TEST(Plucker, NeverRejectsARayTheExactScreenCounts) {
  std::mt19937 g(17);
  uint counted = 0, rejected = 0, rays_n = 0;
  for (int disc = 0; disc < 200; ++disc) {
    const float r = std::pow(10.f, -3.f + 5.f * std::uniform_real_distribution<float>(0.f, 1.f)(g));
    // Discs away from the origin too: the coordinates' own rounding, as far-off vertices have.
    const float3 c = random_unit(g) * (r * std::pow(10.f, 3.f * std::uniform_real_distribution<float>(0.f, 1.f)(g)));
    const float3 n = random_unit(g);
    const RayArrays a = rays_near(g, c, n, r, 8 * 250);
    const TpRays rays = a.rays();
    const TpDiscTriangle t = tp_disc_triangle(n, r);
    const float eps = tp_plane_tolerance(1e-3f * r, c);
    for (uint i = 0; i < a.count; i += TP_LANES) {
      TpCrossings8 x;
      const uint exact = tp_screen8(&rays, i, a.count, c, n, 3u, 1, 1, r * r, eps, &x);
      const uint pre = tp_plucker8(&rays, i, a.count, c, &t);
      ASSERT_EQ(exact & ~pre, 0u) << "disc " << disc << " (r = " << r << ") screen " << i
                                  << ": the pre-test rejects a crossing";
      counted += uint(__builtin_popcount(exact));
      rejected += TP_LANES - uint(__builtin_popcount(pre));
      rays_n += TP_LANES;
    }
  }
  std::printf("%u of %u rays counted, %u rejected by the pre-test\n", counted, rays_n, rejected);
  EXPECT_GT(counted, 20000u);
  EXPECT_GT(rejected, rays_n / 4) << "a pre-test that rejects almost nothing proves nothing here";
}
