// A voxel's cost for a bone in units of the bone's own radius (the relative cost of
// assign_bones.h, which explains why).
//
// In : the bone's judged shape (assign_bones.h: judged_bone_shape; world, m), a voxel
//      centre p (world, m), the bone's distance field there d (m, 0 inside its seeds) and
//      the softening k (m, >= 0); or every bone's fields, shapes and the solid index.
// Out: (r + d) / (r + k) outside the seeds, |p - axis| / (r + k) inside them (continuous
//      at the seeds' surface), r the judged shape's radius at p's projection on the
//      bone's segment; +inf where d is. Dimensionless.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "skelseg/distance/solid_index.h"
#include "skelseg/skeleton/bone_shape.h"

namespace skelseg {

double relative_bone_cost(const BoneShape& judged, const Eigen::Vector3d& p, double d, double k);

// Per bone, per solid id (shapes as assign_bones takes them: the full shapes, judged here).
std::vector<std::vector<float>> relative_bone_costs(const std::vector<std::vector<float>>& distances,
                                                    const SolidIndex& index, const std::vector<BoneShape>& shapes,
                                                    double k);

}  // namespace skelseg
