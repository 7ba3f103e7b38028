// The seeds of one bone's distance field (paper 5.2): the solid voxels whose centres
// lie inside the bone's shape, the convex hull of its two node spheres (Appendix A,
// skeleton/bone_shape.h).
//
// In : the solid index, the bone's shape in WORLD coordinates (m).
// Out: BoneSeeds: solid ids in increasing order. When the shape holds no solid voxel
//      centre (a thin bone, or nodes placed off the toy) the bone is seeded at the one
//      solid voxel whose centre is nearest to the segment c1-c2 (ties: lowest id) and
//      `fallback` is true so the caller can warn. An empty solid gives no seeds.
// Cost: only the voxels of the shape's bounding box are tested (one binary search per
//      grid row), plus one pass over the solid for the fallback.
#pragma once

#include <cstdint>
#include <vector>

#include "skelseg/distance/solid_index.h"
#include "skelseg/skeleton/bone_shape.h"

namespace skelseg {

struct BoneSeeds {
  std::vector<int32_t> voxels;  // solid ids, increasing
  bool fallback = false;        // true: shape held no solid voxel, seeded at the nearest
};

BoneSeeds bone_seeds(const SolidIndex& index, const BoneShape& shape_world);

}  // namespace skelseg
