#include "skelseg/distance/solid_index.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace skelseg {

int32_t SolidIndex::find(int i, int j, int k) const {
  if (i < 0 || j < 0 || k < 0 || i >= grid.dims.x() || j >= grid.dims.y() || k >= grid.dims.z())
    return -1;
  const int64_t d = static_cast<int64_t>(grid.index(i, j, k));
  const auto it = std::lower_bound(dense.begin(), dense.end(), d);
  return (it != dense.end() && *it == d) ? static_cast<int32_t>(it - dense.begin()) : -1;
}

SolidIndex make_solid_index(const VolumeGrid& grid, const std::vector<uint8_t>& solid) {
  if (solid.size() != grid.count())
    throw std::invalid_argument("make_solid_index: the mask has " + std::to_string(solid.size()) +
                                " voxels, the grid " + std::to_string(grid.count()));
  SolidIndex index;
  index.grid = grid;
  const int64_t count = static_cast<int64_t>(solid.size());
  int64_t n = 0;
  for (int64_t d = 0; d < count; ++d) n += solid[d] != 0;
  if (n > std::numeric_limits<int32_t>::max())
    throw std::invalid_argument("make_solid_index: more than 2^31-1 solid voxels");
  index.dense.reserve(n);
  for (int64_t d = 0; d < count; ++d)
    if (solid[d]) index.dense.push_back(d);

  // Dense -> solid id for the neighbour pass, one row (fixed j, k) of three slabs at a
  // time would save memory; a full int32 map is simpler and costs 4 bytes per voxel
  // only while building.
  std::vector<int32_t> id_of(solid.size(), -1);
  for (int32_t s = 0; s < static_cast<int32_t>(n); ++s) id_of[index.dense[s]] = s;

  const int nx = grid.dims.x(), ny = grid.dims.y(), nz = grid.dims.z();
  const int64_t sx = 1, sy = nx, sz = int64_t(nx) * ny;
  index.neighbours.resize(n);
  for (int32_t s = 0; s < static_cast<int32_t>(n); ++s) {
    const int64_t d = index.dense[s];
    const int i = int(d % nx), j = int((d / nx) % ny), k = int(d / sz);
    auto& nb = index.neighbours[s];
    nb[0] = i > 0 ? id_of[d - sx] : -1;
    nb[1] = i + 1 < nx ? id_of[d + sx] : -1;
    nb[2] = j > 0 ? id_of[d - sy] : -1;
    nb[3] = j + 1 < ny ? id_of[d + sy] : -1;
    nb[4] = k > 0 ? id_of[d - sz] : -1;
    nb[5] = k + 1 < nz ? id_of[d + sz] : -1;
  }
  return index;
}

}  // namespace skelseg
