// The whole computation: sample mesh, photon tracing, bucketing and estimation in passes whose
// sums add up, then irradiance E = sum(phi) / (pi r^2) and radiosity B = pi Le + rho E per vertex.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sample_mesh.h"
#include "scene.h"

namespace tpde {

struct Options {
  std::string device = "auto";  // cpu, pocl, opencl, opencl:P:D, auto (PoCL when present)
  std::string estimator = "tpde";  // tpde | photonmap
  uint64_t photons = 1000000;
  float radius = 0.f;           // 0: default_radius(scene, photons)
  uint64_t seed = 1;
  int passes = 1;
  float max_edge = 0.f;         // 0: no refinement
  float crease_degrees = 30.f;
  int max_bounces = 64;
  bool plucker = true;
  int patches_per_face = 0;     // 0: chosen from radius and ray count
  int slabs = 0;                // depth slabs per patch (0: chosen)
  int tile_size = 64;
  uint64_t memory = 0;          // device bytes for rays (0: device limits)
  bool concave_fix = true;      // paper 3.6.1
  bool boundary_fix = true;     // paper 3.6.2
  bool crease_fix = true;       // discs clipped to the free space at creases (disc_clip.h)
  bool progress = false;        // progress lines on stderr
  bool skip_convex_second_hits = true;  // do not search second hits after convex meshes (tracer.h)
  bool grey_one_channel = true;  // carry one power channel when every material is grey
};

struct Stats {
  std::string device;
  uint64_t photons = 0, segments = 0, vertices = 0, triangles = 0, capped_photons = 0, escaped_segments = 0;
  uint64_t candidates = 0, hits = 0, bucket_bytes = 0, device_bytes = 0, clipped_vertices = 0;
  std::string corrections;
  int passes = 0, patches_per_face = 0, slabs = 0, memory_passes = 0;
  int channels = 3;                 // power channels carried: 1 when every material is grey
  uint64_t boundary_corrected = 0;  // crossings whose origin plane cut the disc (the rest: plain area)
  uint64_t binned_rays = 0;  // segment copies in the buckets (one per slab a segment reaches)
  uint64_t convex_meshes = 0, second_hits_skipped = 0;
  double radius = 0, eps = 0;
  double trace_seconds = 0, build_seconds = 0, estimate_seconds = 0, total_seconds = 0;
  nlohmann::json to_json() const;
};

struct Solution {
  SampleMesh mesh;
  std::vector<std::array<double, 3>> irradiance;  // W/m^2 per channel, per sample vertex
  std::vector<std::array<double, 3>> radiosity;
  std::vector<uint64_t> hits;                     // crossings counted per vertex
  std::vector<float> disc_area;                   // area each vertex's sum was divided by
  std::vector<std::string> warnings;              // one line each, for the user
  Stats stats;
};

// The default disc radius for a photon count: 0.038 R (N / 1e6)^(-1/6), R the bounding-sphere radius.
float default_radius(const Scene& s, uint64_t photons);
std::vector<float3> triangle_normals(const Scene& s);
// Resolves "auto" and checks the spec; the name of the back end that will run.
std::string resolve_device(const std::string& spec);

using Logger = std::function<void(const std::string&)>;
Solution solve(const Scene& scene, const Options& o, const Logger& log = nullptr);

}  // namespace tpde
