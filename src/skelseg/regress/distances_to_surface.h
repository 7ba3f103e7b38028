// Distance from points to a triangle mesh's surface (nearest point on any triangle).
//
// In : query points and a mesh (positions, triangles), same frame and units (m).
// Out: per query point its distance to the nearest point of the surface, in the input's
//   units; +infinity for every point when the mesh has no triangle. Exact (closest point
//   on each candidate triangle), accelerated by a uniform grid (uniform_grid.h) whose
//   cell is about twice the mean triangle size; queries run in parallel (TBB),
//   deterministic.
// Errors: a triangle index out of range is std::invalid_argument (a caller bug; read
//   meshes are checked by read_glb_rig).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace skelseg {

std::vector<double> distances_to_surface(const std::vector<Eigen::Vector3f>& queries,
                                         const std::vector<Eigen::Vector3f>& positions,
                                         const std::vector<std::array<int32_t, 3>>& triangles);

// The point of triangle (a, b, c) nearest to p (Voronoi regions of the vertices, edges
// and face).
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace skelseg
