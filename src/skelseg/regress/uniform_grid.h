// A uniform grid over items with bounding boxes, for nearest-item queries (surface
// distance, nearest vertex) without a k-d tree dependency.
//
// build_uniform_grid(boxes, cell): each item is listed in every cell its box touches;
//   cells are cubes of `cell` metres over the boxes' union (at most ~4M cells: the cell
//   grows when needed). nearest_in_grid(grid, query, distance): the item with the
//   smallest distance(item) (ties: the lower index), searching rings of cells outwards
//   from the query's (clamped) cell and stopping once no farther cell can hold a nearer
//   item. `distance` must be the exact distance from the query to the item's geometry,
//   which must lie inside its box. An empty grid gives item -1, distance +infinity.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace skelseg {

struct UniformGrid {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // corner of cell (0, 0, 0), m
  double cell = 1;                                   // m
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();
  std::vector<int32_t> offsets;  // CSR: cell c holds items[offsets[c] .. offsets[c + 1])
  std::vector<int32_t> items;

  bool empty() const { return items.empty(); }
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const {
    Eigen::Vector3i c;
    for (int a = 0; a < 3; ++a) {
      // Clamped as a double before the cast: a far or non-finite point (a broken mesh being
      // judged) must not reach int() out of range, which is undefined behaviour.
      const double f = std::floor((p[a] - origin[a]) / cell);
      c[a] = f >= 0 ? (f < double(dims[a] - 1) ? int(f) : dims[a] - 1) : 0;  // NaN -> 0
    }
    return c;
  }
  size_t index(int x, int y, int z) const { return (size_t(z) * size_t(dims.y()) + size_t(y)) * size_t(dims.x()) + size_t(x); }
};

UniformGrid build_uniform_grid(const std::vector<Eigen::AlignedBox3d>& boxes, double cell);

template <class Distance>
std::pair<int32_t, double> nearest_in_grid(const UniformGrid& grid, const Eigen::Vector3d& query, Distance&& distance) {
  int32_t best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  if (grid.empty()) return {best, best_d};
  const Eigen::Vector3i c = grid.cell_of(query);
  const int max_ring = grid.dims.maxCoeff();
  auto visit = [&](int x, int y, int z) {
    const size_t i = grid.index(x, y, z);
    for (int32_t k = grid.offsets[i]; k < grid.offsets[i + 1]; ++k) {
      const int32_t item = grid.items[size_t(k)];
      const double d = distance(item);
      if (d < best_d || (d == best_d && item < best)) {
        best_d = d;
        best = item;
      }
    }
  };
  for (int r = 0; r <= max_ring; ++r) {
    const Eigen::Vector3i lo = (c.array() - r).max(0), hi = (c.array() + r).min(grid.dims.array() - 1);
    // Only the shell at Chebyshev distance r: inner cells were visited before.
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y) {
        if (std::abs(y - c.y()) == r || std::abs(z - c.z()) == r) {
          for (int x = lo.x(); x <= hi.x(); ++x) visit(x, y, z);
        } else {
          if (c.x() - r >= 0) visit(c.x() - r, y, z);
          if (r > 0 && c.x() + r < grid.dims.x()) visit(c.x() + r, y, z);
        }
      }
    // Any item in a cell beyond ring r is at least r cells away.
    if (best >= 0 && best_d <= r * grid.cell) break;
  }
  return {best, best_d};
}

}  // namespace skelseg
