// The model frame of the outputs (FORMATS.md section 3): +Y up along the ground
// normal, origin on the ground plane under the toy, metres, right-handed.
//
// In : the ground plane (world; normal towards the cameras, i.e. up), the skeleton's
//      node positions (world, m).
// Out: the rigid world -> model transform.
//   origin: the projection onto the plane of the nodes' centroid (the world origin's
//     projection when there are no nodes). The centroid, not the root: a root placed
//     low or off-centre (a tail-heavy quadruped's pelvis) would shift the toy.
//   +Y: the plane's normal.
//   +X: the world axis least aligned with the normal (ties: x before y before z),
//     projected onto the plane and normalised: deterministic for any rig, with no
//     guess of the toy's front (it jumps where two axes tie, so a rig whose up is
//     near a diagonal should give the model frame another way). +Z = X x Y.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "skelseg/cleanup/fit_ground_plane.h"

namespace skelseg {

Eigen::Isometry3d world_to_model(const GroundPlane& ground,
                                 const std::vector<Eigen::Vector3d>& node_positions_world);

}  // namespace skelseg
