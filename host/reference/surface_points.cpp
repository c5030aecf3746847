// Random surface points and their place on a result mesh (surface_points.h).
#include "reference/surface_points.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>

#include "common/rng.h"
#include "common/vec.h"

namespace tpde {
namespace {

// The barycentric weights of the point of triangle abc nearest to p, and that point.
std::array<float, 3> nearest_weights(float3 p, float3 a, float3 b, float3 c) {
  // Ericson, Real-Time Collision Detection, 5.1.5, returning the weights.
  const float3 ab = b - a, ac = c - a, ap = p - a;
  const float d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const float3 bp = p - b;
  const float d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const float v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const float3 cp = p - c;
  const float d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const float w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const float w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const float denom = va + vb + vc;
  if (!(denom != 0)) return {1, 0, 0};
  const float v = vb / denom, w = vc / denom;
  return {1 - v - w, v, w};
}

struct Query {
  const SampleMesh* mesh;
  const std::vector<float3>* fn;
  float3 p, n;
  MeshLocator::Location best;
};

bool query_callback(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<Query*>(args->userPtr);
  const uint32_t t = args->primID;
  if (std::fabs(dot((*q->fn)[t], q->n)) < 0.985f) return false;  // cos 10 degrees
  const auto& tri = q->mesh->tris[t];
  const float3 a = q->mesh->pos[tri[0]], b = q->mesh->pos[tri[1]], c = q->mesh->pos[tri[2]];
  const std::array<float, 3> w = nearest_weights(q->p, a, b, c);
  const float3 x = a * w[0] + b * w[1] + c * w[2];
  const float d = length(x - q->p);
  if (!q->best.found || d < q->best.distance) {
    q->best.found = true, q->best.tri = t, q->best.weight = w, q->best.distance = d;
    if (d < args->query->radius) {
      args->query->radius = d;
      return true;  // the search radius shrank
    }
  }
  return false;
}

}  // namespace

std::vector<SurfaceSample> random_surface_points(const Scene& scene, size_t count, uint64_t seed) {
  std::vector<double> cdf(scene.triangles.size());
  double total = 0;
  for (size_t t = 0; t < cdf.size(); ++t) cdf[t] = total += double(scene.area(uint32_t(t)));
  std::vector<SurfaceSample> out;
  if (!(total > 0)) return out;
  const std::vector<float3> fn = scene.face_normals();
  Rng rng(seed, 0x5eed);
  out.reserve(count);
  while (out.size() < count) {
    const double pick = double(rng.next_u64() >> 11) * 0x1.0p-53 * total;
    const size_t t = std::min(cdf.size() - 1, size_t(std::upper_bound(cdf.begin(), cdf.end(), pick) - cdf.begin()));
    float a = rng.next_float(), b = rng.next_float();
    if (a + b > 1.f) a = 1.f - a, b = 1.f - b;
    const Triangle& T = scene.triangles[t];
    const float3 p0 = scene.positions[T.v[0]], p1 = scene.positions[T.v[1]], p2 = scene.positions[T.v[2]];
    if (!(dot(fn[t], fn[t]) > 0.5f)) continue;
    out.push_back(SurfaceSample{p0 + (p1 - p0) * a + (p2 - p0) * b, fn[t], uint32_t(t)});
  }
  return out;
}

MeshLocator::MeshLocator(const SampleMesh& mesh, const std::array<double, 3>& offset)
    : mesh_(mesh), offset_(offset), shape_(mesh_as_scene(mesh)), fn_(shape_.face_normals()), rtc_(shape_) {}

MeshLocator::Location MeshLocator::locate(const float3& p, const std::array<double, 3>& offset_of_p,
                                          const float3& n) const {
  Query q;
  q.mesh = &mesh_;
  q.fn = &fn_;
  q.p = float3{float(double(p.x) + offset_of_p[0] - offset_[0]), float(double(p.y) + offset_of_p[1] - offset_[1]),
               float(double(p.z) + offset_of_p[2] - offset_[2])};
  q.n = n;
  RTCPointQuery pq;
  pq.x = q.p.x, pq.y = q.p.y, pq.z = q.p.z, pq.time = 0.f, pq.radius = INFINITY;
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  rtcPointQuery(rtc_.get(), &pq, &ctx, query_callback, &q);
  return q.best;
}

double interpolate_irradiance(const Solution& sol, const MeshLocator::Location& l, const float3& n, int channel) {
  double e = 0;
  for (int k = 0; k < 3; ++k) {
    const uint32_t v = sol.mesh.tris[l.tri][size_t(k)];
    const bool front = dot(sol.mesh.nrm[v], n) >= 0.f;
    e += l.weight[size_t(k)] * (front ? sol.irradiance[v] : sol.irradiance_back[v])[size_t(channel)];
  }
  return e;
}

}  // namespace tpde
