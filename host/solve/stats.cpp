// The --stats document: every field of Stats as JSON (README lists them).
#include <nlohmann/json.hpp>

#include <tpde/solution.h>

namespace tpde {

std::string Stats::to_json() const {
  const nlohmann::json j = {{"device", device},
                            {"photons", photons},
                            {"segments", segments},
                            {"vertices", vertices},
                            {"triangles", triangles},
                            {"bytes_per_segment", bytes_per_segment},
                            {"passes", passes},
                            {"memory_passes", memory_passes},
                            {"rounds", rounds},
                            {"stopped_by", stopped_by},
                            {"radius", radius},
                            {"plane_tolerance", eps},
                            {"patches_per_face", patches_per_face},
                            {"slabs", slabs},
                            {"channels", channels},
                            {"binned_rays", binned_rays},
                            {"dropped_copies", dropped_copies},
                            {"convex_meshes", convex_meshes},
                            {"second_hits_skipped", second_hits_skipped},
                            {"two_sided_meshes", two_sided_meshes},
                            {"two_sided_vertices", two_sided_vertices},
                            {"back_hits", back_hits},
                            {"capped_photons", capped_photons},
                            {"escaped_segments", escaped_segments},
                            {"local_segments", local_segments},
                            {"local_escaped_segments", local_escaped_segments},
                            {"open_fraction", open_fraction},
                            {"distant_photons", distant_photons},
                            {"distant_missed_photons", distant_missed_photons},
                            {"trace_seconds", trace_seconds},
                            {"build_seconds", build_seconds},
                            {"embree_seconds", embree_seconds},
                            {"pilot_seconds", pilot_seconds},
                            {"clip_seconds", clip_seconds},
                            {"bucket_seconds", bucket_seconds},
                            {"pair_seconds", pair_seconds},
                            {"estimate_seconds", estimate_seconds},
                            {"total_seconds", total_seconds},
                            {"ranks", ranks},
                            {"rank_trace_seconds", rank_trace_seconds},
                            {"rank_estimate_seconds", rank_estimate_seconds},
                            {"relative_stderr",
                             {{"sides", error_sides},
                              {"rms", error_rms},
                              {"p50", error_p50},
                              {"p90", error_p90},
                              {"p99", error_p99},
                              {"max", error_max}}},
                            {"candidates", candidates},
                            {"hits", hits},
                            {"boundary_corrected_hits", boundary_corrected},
                            {"efficiency", candidates ? double(hits) / double(candidates) : 0.0},
                            {"bucket_bytes", bucket_bytes},
                            {"device_bytes", device_bytes},
                            {"corrections", corrections},
                            {"clipped_vertices", clipped_vertices},
                            {"fitted_vertices", fitted_vertices},
                            {"refine_rounds", refine_rounds},
                            {"refined_vertices", refined_vertices},
                            {"refine_seconds", refine_seconds},
                            {"refine_traced_passes", refine_traced_passes},
                            {"refine_kept_passes", refine_kept_passes},
                            {"exposure", exposure}};
  nlohmann::json out = j;
  if (!camera.empty()) out["camera"] = camera, out["image_exposure"] = image_exposure;
  return out.dump(2) + "\n";
}

}  // namespace tpde
