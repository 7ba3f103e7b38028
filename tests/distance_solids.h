// Small analytic solids for the distance and segmentation tests: a grid, a dense mask
// filled by a predicate on voxel indices, and helpers to look up solid ids.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "skelseg/core/volume.h"
#include "skelseg/distance/solid_index.h"

namespace skelseg::testing {

inline VolumeGrid make_grid(int nx, int ny, int nz, double h) {
  VolumeGrid g;
  g.dims = Eigen::Vector3i(nx, ny, nz);
  g.voxel_size = h;
  return g;
}

inline std::vector<uint8_t> make_mask(const VolumeGrid& g,
                                      const std::function<bool(int, int, int)>& inside) {
  std::vector<uint8_t> m(g.count(), 0);
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i) m[g.index(i, j, k)] = inside(i, j, k) ? 1 : 0;
  return m;
}

}  // namespace skelseg::testing
