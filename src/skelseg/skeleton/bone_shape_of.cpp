#include "skelseg/skeleton/bone_shape_of.h"

#include "skelseg/core/error.h"

namespace skelseg {

BoneShape bone_shape_of(const Skeleton3d& s, const std::pair<int, int>& bone) {
  const SkeletonNode3d& a = s.nodes[size_t(bone.first)];
  const SkeletonNode3d& b = s.nodes[size_t(bone.second)];
  if (!a.radius || !b.radius)
    throw InternalError("bone " + s.tree.bone_name(bone) + " has a node without a radius: run estimate_node_radii first");
  return BoneShape(a.position, *a.radius, b.position, *b.radius);
}

std::vector<BoneShape> bone_shapes_of(const Skeleton3d& s) {
  std::vector<BoneShape> shapes;
  for (const auto& bone : s.tree.bones()) shapes.push_back(bone_shape_of(s, bone));
  return shapes;
}

}  // namespace skelseg
