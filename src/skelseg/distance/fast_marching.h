// Geodesic distance inside a solid from a set of seed voxels: Sethian's fast marching
// method (paper 5.2, [28]), first order, 6-neighbour upwind, over the solid voxels only
// (non-solid voxels and the grid's outside are obstacles the front goes around).
//
// In : the solid index, the voxel size (m), the seeds (solid ids, distance 0; duplicates
//      allowed; an id outside [0, index.size()) is std::invalid_argument), options.
// Out: distance[s] per solid id (resized to index.size()), metres, float; +infinity for
//      voxels no seed reaches (another component) or beyond options.max_distance.
// Update: at a voxel, the smallest known neighbour along each axis gives a <= b <= c;
//   t = a + h; when t > b the 2D quadratic (t-a)^2 + (t-b)^2 = h^2; when that t > c the 3D
//   one. Unlike Dijkstra on the 6-neighbour graph (the city-block metric, up to sqrt(3)
//   too long on diagonals: the paper's Fig. 7 artifacts), this approximates the Euclidean
//   metric; first order, it still overestimates oblique fronts by a few percent.
// Order: an untidy priority queue (fast_marching.cpp): voxels are finalised by buckets
//   1/64 of a voxel wide, so a distance may differ from the exactly ordered method's by
//   about that much (measured: at most 0.0016 voxel). Deterministic: the same inputs give
//   the same bits on any thread count. max_distance is honoured to within one bucket.
// Cost: O(n) with n reached voxels; single-threaded (run bones in parallel).
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "skelseg/distance/solid_index.h"

namespace skelseg {

struct FastMarchingOptions {
  // m; the front stops once it passes this distance (voxels beyond stay +infinity).
  // Default: no limit.
  float max_distance = std::numeric_limits<float>::infinity();
};

void fast_marching(const SolidIndex& index, double voxel_size, const std::vector<int32_t>& seeds,
                   std::vector<float>& distance, const FastMarchingOptions& options = {});

}  // namespace skelseg
