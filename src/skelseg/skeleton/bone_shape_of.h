// The shape of a bone of a 3D skeleton (Appendix A's hull of its two node spheres), in the
// skeleton's world frame (m).
//
// In : the skeleton (every node with a radius: given, or estimated by estimate_node_radii)
//      and a bone as (parent, child) node indices (SkeletonTree::bones()).
// Out: BoneShape(parent position, parent radius, child position, child radius).
// Errors: a node without a radius is an InternalError (the pipeline estimates radii
//   before any stage that needs shapes).
#pragma once

#include <utility>
#include <vector>

#include "skelseg/skeleton/bone_shape.h"
#include "skelseg/skeleton/build_skeleton.h"

namespace skelseg {

BoneShape bone_shape_of(const Skeleton3d& skeleton, const std::pair<int, int>& bone);

// Every bone's shape, in SkeletonTree::bones() order.
std::vector<BoneShape> bone_shapes_of(const Skeleton3d& skeleton);

}  // namespace skelseg
