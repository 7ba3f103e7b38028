// For each query point, the index of the nearest of a set of points (vertices).
//
// In : query points and target points, same frame and units. Out: per query the index
//   of the nearest target (Euclidean; ties: the lower index), -1 when there are no
//   targets. Exact, accelerated by a uniform grid (uniform_grid.h); queries run in
//   parallel (TBB), deterministic.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace skelseg {

std::vector<int32_t> nearest_vertices(const std::vector<Eigen::Vector3f>& queries,
                                      const std::vector<Eigen::Vector3f>& targets);

}  // namespace skelseg
