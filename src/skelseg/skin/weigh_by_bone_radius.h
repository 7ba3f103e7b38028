// A prior on the harmonic weights (harmonic_bone_weights.h): a bone weighs less at a voxel
// the more of its own radii the voxel lies outside the bone's tube.
//
// In : per bone its weight per solid id (changed in place); the solid index; per bone its
//      judged shape (world, m: segment/assign_bones.h's judged_bone_shape, parent-end
//      radius capped at the child-end radius); sigma > 0 (bone radii).
// Out: at each voxel with some weight, w_b *= exp(-(max(0, d_b / (r_b + 1 mm) - 1) / sigma)^2),
//      d_b the distance of the voxel's centre to the bone's segment, r_b the judged radius at
//      its projection; then normalised to sum 1 again (a voxel whose weights all vanish
//      keeps them as they were).
// Why: a thin limb pressed on a fat part (a forearm on a belly, a hand on a wide head) has
//      its core a few voxels from the fat part's skin, so the harmonic weight hands it that
//      skin; in units of each bone's own thickness the skin is far outside the limb's tube
//      and well inside the fat part's. Measured on the eight real-rig cases
//      (tests/test_real_rig_truth.cpp, 2026-12-24; means of dominant joint, gross errors,
//      weight L1), every bone a candidate at a vertex: off 0.754 / 0.046 / 0.501; sigma 0.5
//      0.752 / 0.045 / 0.523, 1 0.762 / 0.041 / 0.487, 2 0.768 / 0.041 / 0.473, 3 0.766 /
//      0.041 / 0.476, 5 0.762 / 0.044 / 0.485; only the bones the cut rule keeps joined
//      (skin_weights.h, the kept form): off 0.745 / 0.059 / 0.514, 1 0.748 / 0.058 / 0.516,
//      2 0.754 / 0.059 / 0.501. The procedural toys' dominant joint: humanoid 85.40 -> 85.43%, quadruped
//      70.24 -> 70.70% (sigma 2). The 1 mm keeps a bone whose radius was guessed small
//      from losing its own skin.
// Deterministic: voxels are independent (tbb::parallel_for over blocks).
#pragma once

#include <vector>

#include "skelseg/distance/solid_index.h"
#include "skelseg/skeleton/bone_shape.h"

namespace skelseg {

// The bone_weights stage's default sigma (config /skin/radius_falloff; 0 there = off).
constexpr double kDefaultRadiusFalloff = 2.0;

void weigh_by_bone_radius(std::vector<std::vector<float>>& weight, const SolidIndex& index,
                          const std::vector<BoneShape>& judged_shapes, double sigma);

}  // namespace skelseg
