// The fusion grid aligned with the model frame (docs/design-notes.md, "Volumes").
//
// In : world_to_model (model frame: +Y along the ground normal, origin on the ground
//      under the toy, metres), the skeleton's node positions (world, m) and radii (m,
//      0 when unknown), the cube's edge (m) and resolution, the margin below the
//      ground (voxels).
// Out: ModelFrame: world_to_model and a VolumeGrid whose axes are the model axes (grid
//      +y = up) and whose cube is centred horizontally on the model origin (the model
//      frame puts it under the toy's centre) and starts `below_ground_voxels` under the
//      ground plane, so the ground is a grid layer. The nodes only check the placement:
//      an edit of a node never moves the cube (and never re-runs fusion).
// Errors: a node (with its sphere) outside the cube is an InputError naming the node
//      farthest out
//      ("node_sources[i]", e.g. "annotations.json:/skeleton/nodes/head") and saying by
//      how much, so the user can move it or enlarge fusion.volume.size_m.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "skelseg/core/volume.h"

namespace skelseg {

struct ModelFrame {
  Eigen::Isometry3d world_to_model = Eigen::Isometry3d::Identity();
  VolumeGrid grid;  // grid_to_world = model_to_world * translation to the cube's corner
};

struct ModelGridOptions {
  double size_m = 0.25;            // cube edge (m): the paper's 25 cm
  int resolution = 128;            // voxels per edge: the paper's 128^3
  double below_ground_voxels = 3;  // the cube starts this far under the ground plane
};

ModelFrame choose_model_grid(const Eigen::Isometry3d& world_to_model,
                             const std::vector<Eigen::Vector3d>& node_positions_world,
                             const std::vector<double>& node_radii,
                             const std::vector<std::string>& node_names,
                             const std::vector<std::string>& node_sources,
                             const ModelGridOptions& options);

}  // namespace skelseg
