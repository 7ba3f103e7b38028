// A bone's core: the solid voxels inside a thinner, shorter copy of the bone's shape. They
// hold the bone's harmonic weight at 1 (skin/harmonic_bone_weights.h) and keep the bone's
// side in the segmentation's cuts (segment/cut_bone_subtrees.h).
//
// In : the solid index; the bone's shape (world, m: skeleton/bone_shape_of.h, the hull of
//      its two node spheres); whether its child node is a leaf (a hand, a head, a tail's
//      tip: nothing continues past it, so that end is not trimmed); options.
// Out: BoneSeeds (distance/bone_seeds.h) of the core: the segment c1 + trim (c2 - c1) ..
//      c2 - trim (c2 - c1) (c2 itself at a leaf), radii scale * the shape's radius at
//      those points, at least one voxel; where the core holds no solid voxel centre, the
//      solid voxel nearest the segment (fallback = true).
// Why a core and not the whole shape: the node spheres fill a limb's cross-section and
//      two bones share the sphere of their joint, so seeds of the full shapes leave no
//      free voxel between neighbouring bones and the weights step from 1 to 1/2 to 0 at
//      the sphere's edge. Artists blend over a span around each joint: measured on the
//      eight real-rig cases (tests/test_real_rig_truth.cpp, 2026-12-24; means of dominant
//      joint, gross errors, weight L1): full shapes 0.752 / 0.050 / 0.533; scale 0.5 with
//      no trim 0.758 / 0.046 / 0.510, trim 0.1 0.758 / 0.045 / 0.503, 0.2 0.754 / 0.045 /
//      0.498, 0.3 0.733 / 0.046 / 0.518; scale 0.35 0.744 / 0.047 / 0.513, 0.7 0.753 /
//      0.044 / 0.512 (trim 0.2).
#pragma once

#include "skelseg/distance/bone_seeds.h"
#include "skelseg/distance/solid_index.h"
#include "skelseg/skeleton/bone_shape.h"

namespace skelseg {

struct BoneCoreOptions {
  double scale = 0.5;   // the core's radii over the shape's, (0, 1]. Default 0.5.
  double trim = 0.15;   // the share of the bone cut off each non-leaf end, [0, 0.5). Default 0.15.
};

BoneSeeds bone_core_seeds(const SolidIndex& index, const BoneShape& shape_world, bool leaf,
                            const BoneCoreOptions& options = {});

}  // namespace skelseg
