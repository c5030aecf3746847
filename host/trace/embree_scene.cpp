// One-geometry Embree scene of a Scene's triangles (embree_scene.h).
#include "trace/embree_scene.h"

#include <stdexcept>

namespace tpde {

EmbreeScene::EmbreeScene(const Scene& s) {
  device_ = rtcNewDevice(nullptr);
  if (!device_) throw std::runtime_error("Embree: cannot create a device");
  scene_ = rtcNewScene(device_);
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
  vertices_.resize(s.positions.size() * 3 + 4);
  for (size_t i = 0; i < s.positions.size(); ++i) {
    vertices_[3 * i] = s.positions[i].x;
    vertices_[3 * i + 1] = s.positions[i].y;
    vertices_[3 * i + 2] = s.positions[i].z;
  }
  indices_.resize(s.triangles.size() * 3);
  for (size_t t = 0; t < s.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) indices_[3 * t + size_t(k)] = s.triangles[t].v[size_t(k)];
  if (!s.triangles.empty()) {
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, vertices_.data(), 0,
                               3 * sizeof(float), s.positions.size());
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, indices_.data(), 0,
                               3 * sizeof(uint32_t), s.triangles.size());
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene_, g);
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(scene_);
  if (rtcGetDeviceError(device_) != RTC_ERROR_NONE) {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
    throw std::runtime_error("Embree: scene build failed");
  }
}

EmbreeScene::~EmbreeScene() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

}  // namespace tpde
