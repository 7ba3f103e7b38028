// A compact index of a solid's voxels, built once and reused by every per-bone loop
// (fast marching, seeding, assignment, cuts), which then run over the solid voxels only.
//
// In : the grid and its dense mask solid[grid.index(i,j,k)] = 1 inside the toy
//      (solid.size() must equal grid.count(), else std::invalid_argument: a caller bug);
//      or the grid and the voxels' dense indices, strictly increasing and inside the grid
//      (else std::invalid_argument), for a small set such as the report's removed voxels:
//      then nothing of the size of the grid is read or allocated.
// Out: SolidIndex: the solid voxels' dense indices in increasing dense order (so solid
//      id s = position in that list is deterministic), and per solid voxel its 6
//      neighbours' solid ids in the order -x, +x, -y, +y, -z, +z (direction d's opposite
//      is d ^ 1); -1 where the neighbour is not solid or outside the grid.
//      More than 2^31 - 1 solid voxels is std::invalid_argument.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "skelseg/core/volume.h"

namespace skelseg {

struct SolidIndex {
  VolumeGrid grid;
  std::vector<int64_t> dense;                      // dense index per solid id, increasing
  std::vector<std::array<int32_t, 6>> neighbours;  // per solid id: -x,+x,-y,+y,-z,+z

  int32_t size() const { return static_cast<int32_t>(dense.size()); }
  // The voxel (i, j, k) of solid id s.
  Eigen::Vector3i voxel(int32_t s) const {
    const int64_t d = dense[s];
    const int64_t nx = grid.dims.x(), ny = grid.dims.y();
    return Eigen::Vector3i(int(d % nx), int((d / nx) % ny), int(d / (nx * ny)));
  }
  Eigen::Vector3d center_world(int32_t s) const {
    const Eigen::Vector3i v = voxel(s);
    return grid.voxel_center_world(v.x(), v.y(), v.z());
  }
  // The solid id of voxel (i, j, k), -1 when it is not solid or outside the grid
  // (binary search: O(log n)).
  int32_t find(int i, int j, int k) const;
};

SolidIndex make_solid_index(const VolumeGrid& grid, const std::vector<uint8_t>& solid);
SolidIndex make_solid_index(const VolumeGrid& grid, std::vector<int64_t> dense);

}  // namespace skelseg
