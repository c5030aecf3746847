// Per sample vertex, the disc sides that turn its sums into irradiance (the area of each side,
// the local-linear fit's rows, the radius) and the irradiance and standard error they give: shared by the
// solve's results (solve.cpp) and the refinement's criterion (refinement.cpp).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "estimate/pass_estimator.h"

namespace tpde {

// Per sample vertex, what turns its sums into irradiance: its disc radius, the area each side's
// sum is divided by, and the local-linear fit's rows of clipped sides (moment_fit.h; {0, 0, 0}:
// the plain estimate).
struct DiscSides {
  std::vector<float> radius, area, area_back;
  std::vector<std::array<double, 3>> fit, fit_back;  // empty without the fit
  // Vertices the refinement added closer than a disc radius to both ends of their edge, with
  // --direct rays: their discs' light (after a diffuse bounce, smooth at that scale) is the mean
  // of the ends', given here (W/m^2 and its standard error, both sides) instead of estimated.
  // Empty when there are none.
  std::vector<uint8_t> given;
  std::vector<std::array<double, 3>> given_e, given_e_back, given_se, given_se_back;
  // What they were given from: the two ends, and the weights of each (front a, b, back a, b), so
  // that a light group's part is given alike (given_sides).
  std::vector<std::array<uint32_t, 2>> given_from;
  std::vector<std::array<float, 4>> given_w;
  bool is_given(size_t v) const { return !given.empty() && given[v]; }
  // Appends the sides of another vertex range (the given ones included).
  void append(const DiscSides& d) {
    const size_t n = radius.size(), m = d.radius.size();
    auto cat = [](auto& a, const auto& b) { a.insert(a.end(), b.begin(), b.end()); };
    cat(radius, d.radius), cat(area, d.area), cat(area_back, d.area_back);
    if (!fit.empty() || !d.fit.empty()) {
      fit.resize(n, {0, 0, 0}), fit_back.resize(n, {0, 0, 0});
      if (d.fit.empty())
        fit.resize(n + m, {0, 0, 0}), fit_back.resize(n + m, {0, 0, 0});
      else
        cat(fit, d.fit), cat(fit_back, d.fit_back);
    }
    if (!given.empty() || !d.given.empty()) {
      for (auto* q : {&given_e, &given_e_back, &given_se, &given_se_back}) q->resize(n, {0, 0, 0});
      given.resize(n, 0), given_from.resize(n, {0, 0}), given_w.resize(n, {0, 0, 0, 0});
      if (d.given.empty()) {
        given.resize(n + m, 0), given_from.resize(n + m, {0, 0}), given_w.resize(n + m, {0, 0, 0, 0});
        for (auto* q : {&given_e, &given_e_back, &given_se, &given_se_back}) q->resize(n + m, {0, 0, 0});
      } else {
        cat(given, d.given), cat(given_e, d.given_e), cat(given_e_back, d.given_e_back);
        cat(given_se, d.given_se), cat(given_se_back, d.given_se_back);
        cat(given_from, d.given_from), cat(given_w, d.given_w);
      }
    }
  }
  // Appends the sides of an estimator's vertices (estimated, not given).
  void append(const PassEstimator& e, bool moment_fit) {
    DiscSides d;
    d.radius = e.disc_radius(), d.area = e.disc_area(), d.area_back = e.disc_area_back();
    if (moment_fit && e.fit_rows(false)) d.fit = *e.fit_rows(false), d.fit_back = *e.fit_rows(true);
    append(d);
  }
};

// E at a side from its sums: the fit's a where the side has a fit row (clamped at 0: with few
// crossings the fitted plane can dip below zero at the vertex), else sum / area.
inline double side_irradiance(double sum, double mu, double mv, const std::array<double, 3>* row, double power,
                              float area, float r) {
  if (row && (*row)[0] > 0)
    return std::max(0.0, (*row)[0] * sum + (*row)[1] * mu + (*row)[2] * mv) * power / (double(r) * r);
  return sum * power / double(area);
}

// The standard error of a side's E from its sum and sum of squares over N photons (the independent
// terms of the sums): (P/A) sqrt(sq - sum^2 / N) for the plain estimate (issue 15). The fit's a
// weighs each crossing by h(q) = c0 + c.q instead, whose mean square over a uniform density is
// c0 (A/r^2) = kappa times that of 1: its standard error is taken as sqrt(kappa) times the plain
// one (exact where the crossings spread evenly over the free region).
inline double side_stderr(double sum, double sq, const std::array<double, 3>* row, double power, float area, float r,
                          double n) {
  const double plain = power / double(area) * std::sqrt(std::max(0.0, sq - sum * sum / n));
  if (row && (*row)[0] > 0) return plain * std::sqrt((*row)[0] * double(area) / (double(r) * r));
  return plain;
}

// Irradiance of vertex v, both sides, per channel.
inline void vertex_irradiance(const VertexSums& sums, const DiscSides& d, size_t v, double power,
                              std::array<double, 3>& front, std::array<double, 3>& back) {
  if (d.is_given(v)) {
    front = d.given_e[v], back = d.given_e_back[v];
    return;
  }
  const float r = d.radius[v];
  const std::array<double, 3>* fit = d.fit.empty() ? nullptr : &d.fit[v];
  const std::array<double, 3>* fit_back = d.fit_back.empty() ? nullptr : &d.fit_back[v];
  const SideSums &f = sums.front[v], &b = sums.back[v];
  for (int c = 0; c < 3; ++c) {
    front[c] = side_irradiance(f.sum[c], f.mom_u[c], f.mom_v[c], fit, power, d.area[v], r);
    back[c] = side_irradiance(b.sum[c], b.mom_u[c], b.mom_v[c], fit_back, power, d.area_back[v], r);
  }
}

// The standard error of vertex v's irradiance, both sides, per channel, over n photons.
inline void vertex_stderr(const VertexSums& sums, const DiscSides& d, size_t v, double power, double n,
                          std::array<double, 3>& front, std::array<double, 3>& back) {
  if (d.is_given(v)) {
    front = d.given_se[v], back = d.given_se_back[v];
    return;
  }
  const float r = d.radius[v];
  const std::array<double, 3>* fit = d.fit.empty() ? nullptr : &d.fit[v];
  const std::array<double, 3>* fit_back = d.fit_back.empty() ? nullptr : &d.fit_back[v];
  const SideSums &f = sums.front[v], &b = sums.back[v];
  for (int c = 0; c < 3; ++c) {
    front[c] = side_stderr(f.sum[c], f.sq[c], fit, power, d.area[v], r, n);
    back[c] = side_stderr(b.sum[c], b.sq[c], fit_back, power, d.area_back[v], r, n);
  }
}

// `d` with its given sides given from `sums` instead (a light group's: the same ends and weights),
// in vertex order, so that an end given in an earlier refinement round is given first.
inline DiscSides given_from_sums(const DiscSides& d, const VertexSums& sums, double power, double n) {
  DiscSides g = d;
  if (g.given.empty() || g.given_from.empty()) return g;
  for (size_t v = 0; v < g.given.size(); ++v) {
    if (!g.given[v]) continue;
    for (auto* q : {&g.given_e[v], &g.given_e_back[v], &g.given_se[v], &g.given_se_back[v]}) *q = {0, 0, 0};
    for (int j = 0; j < 2; ++j) {
      const uint32_t p = g.given_from[v][size_t(j)];
      std::array<double, 3> f, b, sf, sb;
      vertex_irradiance(sums, g, p, power, f, b);
      vertex_stderr(sums, g, p, power, n, sf, sb);
      const double wf = g.given_w[v][size_t(j)], wb = g.given_w[v][size_t(2 + j)];
      for (int c = 0; c < 3; ++c) {
        g.given_e[v][c] += wf * f[c], g.given_se[v][c] += wf * sf[c];
        g.given_e_back[v][c] += wb * b[c], g.given_se_back[v][c] += wb * sb[c];
      }
    }
  }
  return g;
}

// The error bar of a side no segment crossed, in sum units per channel: its estimate is 0 and its
// spread says nothing, but light below what one crossing adds can be there unseen. For a count of
// 0 the one-sided 68.3% upper bound of a Poisson mean is -ln(0.317) = 1.15 crossings, each of the
// run's mean weight. Zero where nothing crossed anywhere (a scene that reflects nothing under
// shadow rays: the discs' part is exactly 0).
inline std::array<double, 3> unseen_weight(const VertexSums& sums) {
  std::array<double, 3> w{0, 0, 0};
  uint64_t hits = 0;
  for (size_t v = 0; v < sums.size(); ++v) {
    hits += sums.front[v].hits + sums.back[v].hits;
    for (int c = 0; c < 3; ++c) w[c] += sums.front[v].sum[c] + sums.back[v].sum[c];
  }
  for (double& x : w) x = hits ? 1.15 * x / double(hits) : 0.0;
  return w;
}

// Vertex v's standard errors (vertex_stderr's, both sides) with the bar of unseen light
// (unseen_weight) on a side no segment crossed, or given as the mean of two such ends (0 with a
// bar of 0: the bar of a whole disc, as the ends' discs mostly are). A back side that was not
// estimated keeps 0: it was not looked at (its hits are 0 by construction). The refinement's
// criterion reads vertex_stderr alone.
inline void unseen_stderr(const VertexSums& sums, const DiscSides& d, size_t v, double power,
                          const std::array<double, 3>& unseen, std::array<double, 3>& front,
                          std::array<double, 3>& back, bool back_estimated) {
  const bool given = d.is_given(v);
  auto zero = [](const std::array<double, 3>& a) { return a[0] == 0 && a[1] == 0 && a[2] == 0; };
  const double whole = M_PI * double(d.radius[v]) * double(d.radius[v]);
  const bool front_unseen = given ? zero(d.given_e[v]) && zero(d.given_se[v]) : sums.front[v].hits == 0;
  const bool back_unseen =
      back_estimated && (given ? zero(d.given_e_back[v]) && zero(d.given_se_back[v]) : sums.back[v].hits == 0);
  for (int c = 0; c < 3; ++c) {
    if (front_unseen) front[c] = unseen[c] * power / (given ? whole : double(d.area[v]));
    if (back_unseen) back[c] = unseen[c] * power / (given ? whole : double(d.area_back[v]));
  }
}

}  // namespace tpde
