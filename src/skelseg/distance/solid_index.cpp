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

namespace {

// The neighbours of index.dense's voxels, through a dense -> solid id map over their
// bounding box only: a full-grid map is 4 bytes per grid voxel of fresh memory, which on
// these VMs costs more than the rest of the work for a small set (the report's layers).
void link_neighbours(SolidIndex& index) {
  const int32_t n = index.size();
  index.neighbours.resize(size_t(n));
  if (n == 0) return;
  Eigen::Vector3i lo = index.voxel(0), hi = lo;
  for (int32_t s = 1; s < n; ++s) {
    const Eigen::Vector3i v = index.voxel(s);
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Eigen::Vector3i box = hi - lo + Eigen::Vector3i::Ones();
  const int64_t bx = box.x(), by = box.y();
  std::vector<int32_t> id_of(size_t(bx * by * box.z()), -1);
  auto local = [&](const Eigen::Vector3i& v) {
    return (int64_t(v.z() - lo.z()) * by + (v.y() - lo.y())) * bx + (v.x() - lo.x());
  };
  for (int32_t s = 0; s < n; ++s) id_of[size_t(local(index.voxel(s)))] = s;
  const int64_t sx = 1, sy = bx, sz = bx * by;
  for (int32_t s = 0; s < n; ++s) {
    const Eigen::Vector3i v = index.voxel(s);
    const int64_t d = local(v);
    auto& nb = index.neighbours[size_t(s)];
    nb[0] = v.x() > lo.x() ? id_of[size_t(d - sx)] : -1;
    nb[1] = v.x() < hi.x() ? id_of[size_t(d + sx)] : -1;
    nb[2] = v.y() > lo.y() ? id_of[size_t(d - sy)] : -1;
    nb[3] = v.y() < hi.y() ? id_of[size_t(d + sy)] : -1;
    nb[4] = v.z() > lo.z() ? id_of[size_t(d - sz)] : -1;
    nb[5] = v.z() < hi.z() ? id_of[size_t(d + sz)] : -1;
  }
}

}  // namespace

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
  link_neighbours(index);
  return index;
}

SolidIndex make_solid_index(const VolumeGrid& grid, std::vector<int64_t> dense) {
  const int64_t count = static_cast<int64_t>(grid.count());
  for (size_t s = 0; s < dense.size(); ++s)
    if (dense[s] < 0 || dense[s] >= count || (s > 0 && dense[s] <= dense[s - 1]))
      throw std::invalid_argument("make_solid_index: dense index " + std::to_string(dense[s]) + " at " +
                                  std::to_string(s) + " is outside the grid or not increasing");
  if (dense.size() > size_t(std::numeric_limits<int32_t>::max()))
    throw std::invalid_argument("make_solid_index: more than 2^31-1 solid voxels");
  SolidIndex index;
  index.grid = grid;
  index.dense = std::move(dense);
  link_neighbours(index);
  return index;
}

}  // namespace skelseg
