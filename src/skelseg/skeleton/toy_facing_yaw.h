// Which way the toy faces, from the names the annotator gave its nodes: the report's
// "front" view then shows the toy's front whatever the model frame's axes (model_frame.h
// picks +X from the world's axes, not from the toy, so that editing a node never moves
// the fusion grid).
//
// In : the skeleton tree and its node positions (model frame: +Y up, m), parallel.
// Out: the yaw (radians, about +Y) that turns the model frame's +Z onto the toy's front:
//      front = (sin yaw, 0, cos yaw). The toy's left is the sum of left - right over the
//      left/right node pairs (names "l_X"/"r_X", "fl_X"/"fr_X", "bl_X"/"br_X", as the
//      templates name them), one per side chain: the first pair down the chain from its
//      start (shoulders, hips: a pose does not swap their sides, crossed legs swap paws)
//      whose nodes lie apart horizontally by 5% of the skeleton's size or more (an
//      artist may put both shoulders on the spine), made horizontal; front = left x up.
//      0 (the model frame's +Z) when no pair counts or they cancel (under 1 mm summed).
// Errors: std::invalid_argument when positions and tree differ in length (a caller bug).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "skelseg/core/rig.h"
#include "skelseg/core/skeleton.h"

namespace skelseg {

double toy_facing_yaw(const SkeletonTree& tree, const std::vector<Eigen::Vector3d>& positions_model);
// The same for a rig's joints (names, parents and positions in the model frame).
double toy_facing_yaw(const std::vector<RigJoint>& joints);

}  // namespace skelseg
