// Each solid voxel's bone (paper 5.2: "associate each voxel with the nearest bone").
//
// In : per bone, its distance field over the solid ids (bone_distances; all fields the
//      same length, else std::invalid_argument).
// Out: BoneAssignment: bone[s] = the bone of least distance at solid id s, ties to the
//      lowest bone index; -1 where every field is +infinity (a part no seed reaches);
//      `unreachable` counts those; voxels_per_bone counts the rest.
// Tie-break (optional, index and shapes both given, shapes[b] = bone b's shape in world
//   coordinates): bones sharing a node share that node's sphere, so the voxels inside it
//   are seeds (distance 0) of several bones at once and "lowest index" would hand a big
//   node sphere (a plush toy's belly or head) to one arbitrary bone. With shapes, equal
//   distances go to the bone whose shape holds the voxel centre deepest (least
//   BoneShape::signed_distance), then to the lowest index.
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

BoneAssignment assign_bones(const std::vector<std::vector<float>>& distances,
                            const SolidIndex* index = nullptr,
                            const std::vector<BoneShape>* shapes = nullptr);

}  // namespace skelseg
