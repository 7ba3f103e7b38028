// A pose file (skelseg-pose/1): how to pose an artist's rigged character (a .glb read by
// read_rigged_model.h) for a synthetic scan, and how its joints map onto a skeleton
// template, so its artist weights become truth for skelseg's rig.
//
//   {"format": "skelseg-pose/1",
//    "name": "fox_tail_around",            // the scan's name (scan.json, truth.json)
//    "model": "Fox.glb",                   // informative: the model the pose was made for
//    "size_m": 0.2,                        // the posed character's longest side (m), 0.05..0.24
//    "rotations": [{"joint": "b_Tail01_012", "axis": [0, 1, 0], "deg": 60}, ...],
//    "skeleton": {
//      "template": "quadruped",            // humanoid | quadruped (FORMATS.md section 2)
//      "nodes": {"pelvis": {"joint": "b_Hip_01"}, "nose": {"end_of": ["b_Head_05"]}, ...},
//      "weights": {"b_Hip_01": "pelvis", "b_Tail01_012": "pelvis", ...}}}
//
// skeleton: the object inline, or the name of a JSON file beside the pose file holding it.
// rotations: applied in order, each about the joint's posed position (or, with "about", the
//   posed position of another joint: an IK target parented elsewhere, such as a foot, can
//   turn with its leg), turning the joint and everything under it; axis in the model's
//   scene frame (glTF: +Y up), degrees.
// nodes: every template node, either at an artist joint ("joint"; the click goes on the
//   limb's centre at the joint's height, not on the joint, which artists often place off
//   the limb's axis) or at the centre of the surface that the listed joints dominate
//   ("end_of": a limb's end, such as a hand, a head or a nose).
// weights: each artist joint's weight goes to a node's joint (the node whose joint moves
//   that part: a joint moves the bones that leave its node, FORMATS.md section 3); a joint
//   not listed gives its weight where its nearest listed ancestor does. A node with no
//   bone leaving it (a leaf) cannot take weight.
// Errors: InputError(file, JSON pointer, ...) for a bad or missing field, an unknown
//   node, a template node without a place; the joints are checked against the model by
//   make_rigged_toy (rigged_toy.h).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "skelseg/core/skeleton.h"

namespace skelseg {

struct ModelPoseRotation {
  std::string joint;
  std::string about;  // the pivot's joint; empty: the joint itself
  Eigen::Vector3d axis = Eigen::Vector3d::UnitY();  // unit, scene frame
  double degrees = 0;
};

struct ModelPoseNode {
  std::string joint;                // at this artist joint (limb-centred), or
  std::vector<std::string> end_of;  // at the centre of these joints' surface
};

struct ModelPose {
  std::string file;  // for errors
  std::string name;
  std::string model;
  double size_m = 0.2;
  std::vector<ModelPoseRotation> rotations;
  std::string skeleton_file, skeleton_pointer;  // where the skeleton object is, for errors
  std::string skeleton_template;
  SkeletonTree tree;
  std::vector<ModelPoseNode> nodes;                  // parallel to tree.names
  std::map<std::string, std::string> weights;      // artist joint -> node name
};

ModelPose read_model_pose(const std::filesystem::path& path);

}  // namespace skelseg
