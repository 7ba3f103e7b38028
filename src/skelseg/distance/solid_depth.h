// Each solid voxel's depth: how far it lies inside the solid.
//
// In : the solid index.
// Out: per solid id the first-order fast-marching distance (voxels) from the solid's
//      boundary voxels (those with a non-solid face neighbour, depth 0); a solid voxel no
//      boundary reaches (none: every finite solid has a boundary) gets 0.
#pragma once

#include <vector>

#include "skelseg/distance/solid_index.h"

namespace skelseg {

std::vector<float> solid_depth(const SolidIndex& index);

}  // namespace skelseg
