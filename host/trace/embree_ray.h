// One place that fills an Embree ray-hit record (mask, flags and time set as Embree 3 needs them).
#pragma once
#include <embree3/rtcore.h>

#include <tpde/types.h>

namespace tpde {

inline RTCRayHit make_rayhit(const float3& o, const float3& d, float tnear, float tfar) {
  RTCRayHit rh;
  rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z;
  rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
  rh.ray.tnear = tnear;
  rh.ray.tfar = tfar;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.flags = 0;
  rh.ray.time = 0.f;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

}  // namespace tpde
