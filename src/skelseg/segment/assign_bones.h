// Each solid voxel's bone (paper 5.2: "associate each voxel with the nearest bone").
//
// In : per bone, its distance field over the solid ids (bone_distances; all fields the
//      same length, else std::invalid_argument).
// Out: BoneAssignment: bone[s] = the bone of least distance at solid id s, ties to the
//      lowest bone index; -1 where every field is +infinity (a part no seed reaches);
//      `unreachable` counts those; voxels_per_bone counts the rest.
// Tie-break (optional, index and shapes both given, shapes[b] = bone b's shape in world
//   coordinates, built parent first: BoneShape(parent node, r, child node, r)): bones
//   sharing a node share that node's sphere, so the voxels inside it are seeds (distance
//   0) of several bones at once and "lowest index" would hand a big node sphere (a plush
//   toy's belly or head) to one arbitrary bone. With shapes, equal distances go to the
//   bone whose judged shape holds the voxel centre deepest (least signed distance), then
//   to the lowest index. The judged shape is the bone's hull with its parent-end radius
//   capped at its child-end radius: a node sphere is sized for the body at that node,
//   not for each thin bone leaving it (tail, hip, shoulder, nose), which the full hull
//   would hand the whole sphere. Measured on the synthetic toys (test_segment_truth):
//   quadruped label accuracy 0.695 -> 0.964, humanoid 0.872 -> 0.868.
// Known limits (humanoid, seed 7, shell = surface voxels: 0.8975; the issue wants 0.97):
//   most shell errors are ties inside shared node spheres, where the truth boundary is
//   the crossing of two overlapping primitives' surfaces that no node sphere encodes:
//   the chest's back just above the spine node goes to pelvis->spine (the capped chest
//   is a 0.026 m cylinder, the spine sphere 0.032 m), its top below the head sphere to
//   neck->head, the thigh tops inside the (oversized, 0.035 m) pelvis sphere to
//   pelvis->spine. Tried and rejected (shell accuracy humanoid / quadruped, given radii):
//   nearest segment among the containing capped shapes 0.884 / 0.958; relative depth
//   (distance to segment / full-hull radius) 0.869 / 0.865, the same with capped radii
//   0.911 / 0.966 (all voxels: quadruped 0.964 -> 0.915); full hull 0.867 / 0.721;
//   linear radius profile of the capped shape 0.906 / 0.970; node radii capped at the
//   inscribed sphere (estimate_node_radius) 0.844 / 0.944. The rule is knife-edge: a
//   1 mm smaller child radius at a knee hands the whole knee sphere to the thigh.
#pragma once

#include <cstdint>
#include <vector>

#include "skelseg/distance/solid_index.h"
#include "skelseg/skeleton/bone_shape.h"

namespace skelseg {

struct BoneAssignment {
  std::vector<int32_t> bone;             // per solid id; -1 unreachable
  int64_t unreachable = 0;               // voxels with bone -1
  std::vector<int64_t> voxels_per_bone;  // per bone
};

// The shape a tie is judged by (see above): sh with its parent-end radius (r1) capped
// at its child-end radius (r2). Also judges which bone a surface vertex lies on
// (mesh/relabel_by_bone_shapes.h).
BoneShape judged_bone_shape(const BoneShape& sh);

BoneAssignment assign_bones(const std::vector<std::vector<float>>& distances,
                            const SolidIndex* index = nullptr,
                            const std::vector<BoneShape>* shapes = nullptr);

}  // namespace skelseg
