// The fusion stage of the pipeline.
//
// fuse_tsdf (options section "fusion", version 1): into an axis-aligned world cube.
//   In : scan (the job's Scan). Out: tsdf_volume (TsdfVolume).
//   Options, with defaults (the paper's: a 0.25 m cube at 128^3):
//     truncation_voxels 4.0, max_weight 64.0, min_depth_m 0.05, max_depth_m 4.0,
//     integrate_color true, color_silhouette_margin 2   (see integrate_frame.h)
//     volume.size_m 0.25, volume.resolution 128, volume.origin [] (minimum corner in
//     world metres; [] = centred where the cameras' optical axes meet),
//     volume.use_scan_hint true (a scan's own "volume" wins over the three above).
//   Counts: frames, depth_pixels, observed_voxels, surface_voxels, resolution.
// fuse_tsdf_model (section "fusion", version 1): into the model-aligned grid.
//   In : scan, frame (ModelFrame, from the model_frame stage). Out: tsdf_volume.
//   Options: the six fusion options above (the grid comes with the frame).
#pragma once

#include <nlohmann/json.hpp>

#include "skelseg/core/scan.h"
#include "skelseg/core/volume.h"
#include "skelseg/skeleton/register_skeleton_stages.h"  // ModelFrame, the fusion grid
#include "skelseg/fusion/integrate_frame.h"
#include "skelseg/pipeline/artifact.h"
#include "skelseg/pipeline/stage_registry.h"

namespace skelseg {

template <>
struct ArtifactTraits<TsdfVolume> {
  static constexpr const char* type = "tsdf_volume";
  static std::string serialize(const TsdfVolume& volume);
  static TsdfVolume deserialize(const std::string& bytes);
};

// The integration options of the "fusion" section, and the world cube's "volume" options.
nlohmann::json default_fusion_options();
nlohmann::json default_world_volume_options();

// Fusion options and the volume grid from a resolved "fusion" section and the scan.
// Out-of-range values are InputErrors naming "config:/fusion/<key>".
FuseOptions fuse_options_from_json(const nlohmann::json& options);
VolumeGrid volume_grid_from_json(const nlohmann::json& options, const Scan& scan);

void register_fusion_stages(StageRegistry& registry);

}  // namespace skelseg
