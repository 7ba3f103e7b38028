// Linear blend skinning of a rig under a pose, for previews (the report's posed
// renders) and for checking the weights.
//
// A pose gives each joint a local rotation about the joint's rest position; the rest
// pose is the scanned pose (identity rotations, joints at the node positions, axes the
// model frame's). Rotations compose down the tree: joint j's posed transform is
//   G_j = G_parent(j) * T(p_j - p_parent(j)) * R_j   (G_root = T(p_root) * R_root),
// so R_j's axis is expressed in the parent's posed frame (the model frame at rest), and
// the skinning transform is M_j = G_j * T(-p_j).
// In : the rig (joints, mesh in the model frame, m, skin weights parallel to the mesh's
//      vertices), the pose (one rotation per joint; an empty rotation list = rest pose).
// Out: PosedMesh: positions (model frame, m) = sum_j w_j M_j p; normals = the weighted
//      rotations applied to the rest normals, renormalised (empty when the mesh has
//      none).
// Errors (std::invalid_argument, a caller bug): a pose or skin not sized to the rig, a
//      joint index out of range, a joint listed after its child.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "skelseg/core/rig.h"

namespace skelseg {

struct RigPose {
  std::string name;                           // e.g. "arms_raised"
  std::vector<Eigen::Quaterniond> rotation;   // per joint (Rig::joints order), unit
};

struct PosedMesh {
  std::vector<Eigen::Vector3f> positions;  // model frame, m
  std::vector<Eigen::Vector3f> normals;    // unit; empty when the rest mesh has none
};

// The rest pose of a rig with `joints` joints: every rotation the identity.
RigPose rest_pose(size_t joints);

// Per joint the skinning transform M_j (model frame, m) of the pose.
std::vector<Eigen::Isometry3d> joint_skinning_transforms(const std::vector<RigJoint>& joints,
                                                         const RigPose& pose);

PosedMesh pose_rig(const Rig& rig, const RigPose& pose);

}  // namespace skelseg
