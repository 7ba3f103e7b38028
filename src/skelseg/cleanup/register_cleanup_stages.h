// The clean-up stages of the pipeline.
//
// fit_ground_plane (options section "ground", version 1)
//   In : scan, annotations. Out: ground_plane (GroundPlane, world).
//   Options: inlier_threshold_m 0.003 (RANSAC inlier distance), click_search_radius_px
//     4.0 (a click without depth takes the nearest depth within this radius),
//     max_ransac_iterations 1000.
//   Counts: points, inliers, rejected.
// clean_volume (options section "cleanup", version 1)
//   In : tsdf (the fused TsdfVolume in the model-aligned grid), frame (ModelFrame).
//   Out: clean_volume (CleanVolume: the cleaned signed volume, negative inside, and the
//   solid voxel set; see clean_volume.h).
//   Options: ground_margin_voxels 1.0, surface_epsilon_voxels 0.05.
//   Counts: ground_removed, ground_removed_occupied, interior_artifacts_removed,
//   filled_unobserved, filled, solid, bottom_cap.
// extract_surface_colors (no options, version 1)
//   In : tsdf (TsdfVolume), clean (CleanVolume). Out: surface_colors (SurfaceColors: the
//   near-surface colours and the removed observed voxels; extract_surface_colors.h), so
//   that meshing and the report never need the whole TSDF on a cached rerun.
//   Counts: colored_voxels, ground_observed, filled_observed_free.
#pragma once

#include "skelseg/cleanup/clean_volume.h"
#include "skelseg/cleanup/extract_surface_colors.h"
#include "skelseg/cleanup/fit_ground_plane.h"
#include "skelseg/pipeline/artifact.h"
#include "skelseg/pipeline/stage_registry.h"

namespace skelseg {

template <>
struct ArtifactTraits<GroundPlane> {
  static constexpr const char* type = "ground_plane";
  static std::string serialize(const GroundPlane& plane);
  static GroundPlane deserialize(const std::string& bytes);
};

template <>
struct ArtifactTraits<CleanVolume> {
  static constexpr const char* type = "clean_volume";
  static std::string serialize(const CleanVolume& volume);
  static CleanVolume deserialize(const std::string& bytes);
};

template <>
struct ArtifactTraits<SurfaceColors> {
  static constexpr const char* type = "surface_colors";
  static std::string serialize(const SurfaceColors& colors);
  static SurfaceColors deserialize(const std::string& bytes);
};

void register_cleanup_stages(StageRegistry& registry);

}  // namespace skelseg
