// The discs' smoothing bias from a quadratic fitted to each vertex's neighbourhood
// (smoothing_bias.h).
#include "solve/smoothing_bias.h"

#include <tbb/parallel_for.h>

#include <cmath>

#include "common/vec.h"

namespace tpde {
namespace {

// Solves the symmetric 4x4 system m x = b by Gaussian elimination with partial pivoting; false
// when a pivot is under `tiny` times the largest diagonal (the neighbours do not span the plane).
bool solve4(std::array<std::array<double, 4>, 4> m, std::array<double, 4>& x) {
  double scale = 0;
  for (int i = 0; i < 4; ++i) scale = std::max(scale, std::fabs(m[size_t(i)][size_t(i)]));
  const double tiny = 1e-9 * scale;
  for (int c = 0; c < 4; ++c) {
    int p = c;
    for (int r = c + 1; r < 4; ++r)
      if (std::fabs(m[size_t(r)][size_t(c)]) > std::fabs(m[size_t(p)][size_t(c)])) p = r;
    if (!(std::fabs(m[size_t(p)][size_t(c)]) > tiny)) return false;
    std::swap(m[size_t(p)], m[size_t(c)]), std::swap(x[size_t(p)], x[size_t(c)]);
    for (int r = 0; r < 4; ++r) {
      if (r == c) continue;
      const double f = m[size_t(r)][size_t(c)] / m[size_t(c)][size_t(c)];
      for (int k = c; k < 4; ++k) m[size_t(r)][size_t(k)] -= f * m[size_t(c)][size_t(k)];
      x[size_t(r)] -= f * x[size_t(c)];
    }
  }
  for (int i = 0; i < 4; ++i) x[size_t(i)] /= m[size_t(i)][size_t(i)];
  return true;
}

}  // namespace

SideBias smoothing_bias(const SampleMesh& mesh, const VertexRings& rings, const std::vector<float>& radius,
                        const std::vector<uint8_t>& two_sided, const std::vector<std::array<double, 3>>& e,
                        const std::vector<std::array<double, 3>>& e_back, const std::vector<std::array<double, 3>>& se,
                        const std::vector<std::array<double, 3>>& se_back) {
  const size_t nv = mesh.size();
  SideBias out;
  out.front.assign(nv, {0, 0, 0}), out.back.assign(nv, {0, 0, 0});
  if (radius.size() != nv || e.size() != nv || rings.start.size() != nv + 1) return out;
  auto is_two_sided = [&](size_t v) { return !two_sided.empty() && two_sided[v]; };
  tbb::parallel_for(size_t(0), nv, [&](size_t v) {
    const float r = radius[v];
    if (!(r > 0)) return;
    const float3 n = mesh.nrm[v];
    const float3 t1 = normalize(std::fabs(n.x) < 0.9f ? cross(n, float3{1, 0, 0}) : cross(n, float3{0, 1, 0}));
    const float3 t2 = cross(n, t1);
    for (int side = 0; side < (is_two_sided(v) ? 2 : 1); ++side) {
      // The design f(s) = c0 + g.s + q |s|^2 in units of r (s = the tangent-plane offset / r), so
      // that the disc's bias, (r^2 / 8) 4 q / r^2, is q / 2.
      struct Row {
        double x, y;
        uint32_t u;
      };
      std::vector<Row> rows;
      for (uint64_t k = rings.start[v]; k < rings.start[v + 1]; ++k) {
        const uint32_t u = rings.ids[k];
        if (side && !is_two_sided(u)) continue;
        const float3 d = mesh.pos[u] - mesh.pos[v];
        rows.push_back({double(dot(d, t1)) / r, double(dot(d, t2)) / r, u});
      }
      if (rows.size() < 6) continue;  // fewer than two points beyond the four unknowns
      std::array<std::array<double, 4>, 4> m{};
      for (const Row& w : rows) {
        const double f[4] = {1, w.x, w.y, w.x * w.x + w.y * w.y};
        for (int i = 0; i < 4; ++i)
          for (int j = 0; j < 4; ++j) m[size_t(i)][size_t(j)] += f[i] * f[j];
      }
      // The row of the pseudo-inverse that gives q: q = sum_u c_u E_u, c_u = (M^-1 f_u)[3].
      std::array<double, 4> unit{0, 0, 0, 1};
      if (!solve4(m, unit)) continue;  // M^-1 e_3 (M symmetric), so c_u = f_u . that
      std::array<double, 3> q{0, 0, 0}, var{0, 0, 0};
      for (const Row& w : rows) {
        const double c = unit[0] + unit[1] * w.x + unit[2] * w.y + unit[3] * (w.x * w.x + w.y * w.y);
        const auto& eu = side ? e_back[w.u] : e[w.u];
        const auto& su = side ? se_back[w.u] : se[w.u];
        for (int ch = 0; ch < 3; ++ch)
          q[size_t(ch)] += c * eu[size_t(ch)], var[size_t(ch)] += c * c * su[size_t(ch)] * su[size_t(ch)];
      }
      auto& b = side ? out.back[v] : out.front[v];
      for (int ch = 0; ch < 3; ++ch) {
        const double raw = q[size_t(ch)] / 2, noise = var[size_t(ch)] / 4;
        b[size_t(ch)] = raw * raw > noise ? raw * (1 - noise / (raw * raw)) : 0.0;
      }
    }
  });
  return out;
}

}  // namespace tpde
