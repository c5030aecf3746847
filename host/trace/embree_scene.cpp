// One-geometry Embree scene of a Scene's triangles (embree_scene.h).
#include "trace/embree_scene.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tpde {

std::vector<uint32_t> triangle_indices(const Scene& s) {
  std::vector<uint32_t> out(s.triangles.size() * 3);
  for (size_t t = 0; t < s.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) out[3 * t + size_t(k)] = s.triangles[t].v[size_t(k)];
  return out;
}

namespace {

std::vector<uint32_t> triangle_indices(const SampleMesh& m) {
  std::vector<uint32_t> out(m.tris.size() * 3);
  for (size_t t = 0; t < m.tris.size(); ++t)
    for (int k = 0; k < 3; ++k) out[3 * t + size_t(k)] = m.tris[t][size_t(k)];
  return out;
}

}  // namespace

EmbreeScene::EmbreeScene(const std::vector<float3>& positions, std::vector<uint32_t> indices,
                         const std::vector<Part>& parts, RTCFilterFunctionN filter)
    : indices_(std::move(indices)) {
  device_ = rtcNewDevice(nullptr);
  if (!device_) throw std::runtime_error("Embree: cannot create a device");
  scene_ = rtcNewScene(device_);
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
  vertices_.resize(positions.size() * 3 + 4);
  for (size_t i = 0; i < positions.size(); ++i) {
    vertices_[3 * i] = positions[i].x;
    vertices_[3 * i + 1] = positions[i].y;
    vertices_[3 * i + 2] = positions[i].z;
  }
  for (size_t p = 0; p < parts.size(); ++p) {
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, vertices_.data(), 0, 3 * sizeof(float),
                               positions.size());
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, indices_.data(),
                               3 * sizeof(uint32_t) * parts[p].first_tri, 3 * sizeof(uint32_t), parts[p].count);
    if (filter) rtcSetGeometryIntersectFilterFunction(g, filter);
    rtcCommitGeometry(g);
    rtcAttachGeometryByID(scene_, g, unsigned(p));
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(scene_);
  if (rtcGetDeviceError(device_) != RTC_ERROR_NONE) {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
    throw std::runtime_error("Embree: scene build failed");
  }
}

EmbreeScene::EmbreeScene(const Scene& s)
    : EmbreeScene(s.positions, triangle_indices(s),
                  s.triangles.empty() ? std::vector<Part>{} : std::vector<Part>{Part{0, s.triangles.size()}}) {
  face_n_ = s.face_normals();
}

EmbreeScene::EmbreeScene(const SampleMesh& m)
    : EmbreeScene(m.pos, triangle_indices(m),
                  m.tris.empty() ? std::vector<Part>{} : std::vector<Part>{Part{0, m.tris.size()}}) {}

namespace {

struct NearQuery {
  const Scene* s;
  const std::vector<float3>* fn;
  std::vector<uint32_t>* out;
};

bool near_face(RTCPointQueryFunctionArguments* a) {
  const auto* q = static_cast<NearQuery*>(a->userPtr);
  const Triangle& t = q->s->triangles[a->primID];
  const float3 p{a->query->x, a->query->y, a->query->z};
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY}, d2 = 0.f;
  for (uint32_t v : t.v) {
    const float x[3] = {q->s->positions[v].x, q->s->positions[v].y, q->s->positions[v].z};
    for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], x[c]), hi[c] = std::max(hi[c], x[c]);
  }
  const float pc[3] = {p.x, p.y, p.z};
  for (int c = 0; c < 3; ++c) {
    const float e = pc[c] < lo[c] ? lo[c] - pc[c] : (pc[c] > hi[c] ? pc[c] - hi[c] : 0.f);
    d2 += e * e;
  }
  const float3 a0 = q->s->positions[t.v[0]], n = (*q->fn)[a->primID];
  const float plane = std::fabs((p.x - a0.x) * n.x + (p.y - a0.y) * n.y + (p.z - a0.z) * n.z);
  if (d2 <= a->query->radius * a->query->radius && plane <= a->query->radius) q->out->push_back(a->primID);
  return false;
}

}  // namespace

void EmbreeScene::faces_near(const Scene& s, float3 p, float radius, std::vector<uint32_t>& out) const {
  RTCPointQuery q;
  q.x = p.x, q.y = p.y, q.z = p.z, q.time = 0.f, q.radius = radius;
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  NearQuery nq{&s, &face_n_, &out};
  rtcPointQuery(scene_, &q, &ctx, near_face, &nq);
}

Scene mesh_as_scene(const SampleMesh& m) {
  Scene s;
  s.positions = m.pos;
  s.triangles.reserve(m.tris.size());
  for (const auto& t : m.tris) {
    Triangle tri;
    tri.v = t;
    tri.n = {-1, -1, -1};
    tri.material = 0;
    tri.mesh = 0;
    s.triangles.push_back(tri);
  }
  return s;
}

EmbreeScene::~EmbreeScene() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

}  // namespace tpde
