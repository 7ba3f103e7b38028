// The skeleton stages of the pipeline.
//
// triangulate_nodes (options section "skeleton", version 1)
//   In : scan, annotations. Out: skeleton (Skeleton3d: every node's world position,
//   radius when given, per-click reprojection errors).
//   Options: max_reprojection_px 5.0 (a node whose worst click is farther off is an
//     error naming it), min_ray_angle_deg 3.0 (clicks whose rays are closer to parallel
//     cannot place a node in depth).
//   Counts: nodes, triangulated, given (positions given in the annotations).
// model_frame (options section "fusion", version 1)
//   In : scan (for its volume hint), annotations (to name nodes in errors), ground
//   (GroundPlane), skeleton. Out: model_frame
//   (world_to_model and the model-aligned fusion grid, choose_model_grid.h).
//   Options: volume.size_m 0.25, volume.resolution 128, volume.use_scan_hint true (the
//     scan's hint gives size and resolution; the cube is always placed on the ground
//     around the skeleton), volume.below_ground_voxels 3.
//   The model origin lies under the cameras' optical axes' meeting point (the nodes'
//   centroid for rigs whose axes do not meet), so node edits never move the frame.
//   A node outside the volume is an error naming the node farthest out.
#pragma once

#include "skelseg/pipeline/artifact.h"
#include "skelseg/pipeline/stage_registry.h"
#include "skelseg/skeleton/build_skeleton.h"
#include "skelseg/skeleton/choose_model_grid.h"

namespace skelseg {

template <>
struct ArtifactTraits<Skeleton3d> {
  static constexpr const char* type = "skeleton";
  static std::string serialize(const Skeleton3d& skeleton);
  static Skeleton3d deserialize(const std::string& bytes);
  // For a per-bone stage: the digest of that bone's two nodes only, so an edit of one
  // node re-runs only the bones that touch it. As a key slice: "tree" (names and parents)
  // and "nodes" (those, positions and reprojection errors: no radii). Anything else: the
  // whole digest.
  static std::string digest_for(const Skeleton3d& skeleton, const std::string& item);
};

template <>
struct ArtifactTraits<ModelFrame> {
  static constexpr const char* type = "model_frame";
  static std::string serialize(const ModelFrame& frame);
  static ModelFrame deserialize(const std::string& bytes);
};

void register_skeleton_stages(StageRegistry& registry);

}  // namespace skelseg
