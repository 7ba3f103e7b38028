// The distance field of every bone (paper 5.2): one fast marching run per bone from
// that bone's seeds, the bones in parallel (tbb::parallel_for; each run is independent
// and single-threaded, so the result is identical for any thread count).
//
// In : the solid index (its grid's voxel_size is the step, m), seeds per bone (solid ids),
//      fast marching options.
// Out: per bone, distance per solid id (m, float, +infinity where unreachable).
//      Memory: 4 bytes x solid voxels x bones for the result, plus per running bone
//      20 bytes per solid voxel of scratch (fast_marching.cpp's per-voxel record).
#pragma once

#include <cstdint>
#include <vector>

#include "skelseg/distance/fast_marching.h"
#include "skelseg/distance/solid_index.h"

namespace skelseg {

std::vector<std::vector<float>> bone_distances(
    const SolidIndex& index, const std::vector<std::vector<int32_t>>& seeds_per_bone,
    const FastMarchingOptions& options = {});

}  // namespace skelseg
