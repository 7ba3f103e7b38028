// A solid voxel's conductance for the harmonic weights (harmonic_bone_weights.h): its
// depth in the solid, raised to a power.
//
// In : the solid index; the exponent p >= 0.
// Out: per solid id (d + 1/2)^p, d = the voxel's depth (distance/solid_depth.h, voxels).
// Why: a harmonic weight is the chance that a random walk from the voxel reaches the
//      bone's seeds first. With a uniform conductance the skin of a fat part (the side of
//      a wide head, a belly) goes to a thin limb lying on it, whose seeds are a few voxels
//      away, rather than to its own bone's core, ten voxels in. A conductance growing
//      with depth makes the walk drift inwards, into the core of the part it is on, and a
//      contact between two parts, shallow on both sides, conducts little. Measured on the
//      eight real-rig cases (tests/test_real_rig_truth.cpp, 2026-12-24; means of dominant
//      joint, gross errors, weight L1; the seeds of bone_core_seeds.h, scale 0.5, trim
//      0.2): p = 2 0.750 / 0.048 / 0.516, 4 0.754 / 0.046 / 0.504, 6 0.754 / 0.045 / 0.498,
//      8 0.745 / 0.053 / 0.518; with full-shape seeds p = 0 0.731 / 0.067 / 0.569, 6 0.752 /
//      0.050 / 0.533.
#pragma once

#include <vector>

#include "skelseg/distance/solid_index.h"

namespace skelseg {

// The bone_weights stage's default exponent (config /skin/depth_exponent).
constexpr double kDefaultDepthExponent = 6.0;

std::vector<float> depth_conductance(const SolidIndex& index, double exponent);

}  // namespace skelseg
