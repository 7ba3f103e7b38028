// A node's radius when the annotations give none: the Euclidean distance from the node
// to the solid's boundary, found by searching outward around the node.
//
// In : the grid and its dense solid mask (solid.size() == grid.count(), else
//      std::invalid_argument), the node position (world, m), options.
// Out: radius (m) = scale * d, at least voxel_size / 2, where d is the distance from
//      the node to the nearest non-solid voxel centre (the grid's outside counts as
//      non-solid). No half-voxel correction: along one ray the first non-solid centre
//      lies 0 to 1 voxel beyond the surface, but d is the minimum over every centre
//      around the node, and around a curved part (a limb, a head) some centre always
//      sits just outside the surface. Measured on the synthetic toys (128^3 over
//      0.25 m): d is within 0.1 voxel of the true limb, head and chest radii; d - h/2
//      was half a voxel short everywhere, which thinned every seed and cost 9 points of
//      quadruped surface label accuracy (test_segment_truth). For a node on a limb's
//      axis this is the limb's radius, which is what the node sphere should span so its
//      bone's seeds fill the limb's cross-section. scale (default 1) shrinks the sphere
//      where the user wants a margin. A node outside the solid gets voxel_size/2.
//      When nothing non-solid lies within max_search_m, the radius is max_search_m.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "skelseg/core/volume.h"

namespace skelseg {

struct NodeRadiusOptions {
  double scale = 1.0;         // multiplies the boundary distance
  double max_search_m = 0.1;  // m; the search stops at this distance
};

double estimate_node_radius(const VolumeGrid& grid, const std::vector<uint8_t>& solid,
                            const Eigen::Vector3d& node_world,
                            const NodeRadiusOptions& options = {});

}  // namespace skelseg
