#include "skelseg/regress/uniform_grid.h"

#include <stdexcept>

namespace skelseg {

UniformGrid build_uniform_grid(const std::vector<Eigen::AlignedBox3d>& boxes, double cell) {
  if (!(cell > 0)) throw std::invalid_argument("build_uniform_grid: the cell size must be positive");
  UniformGrid grid;
  if (boxes.empty()) return grid;
  Eigen::AlignedBox3d all;
  for (const auto& b : boxes) all.extend(b);
  const Eigen::Vector3d extent = all.sizes();
  const double kMaxCells = 4e6;
  while ((std::floor(extent.x() / cell) + 1) * (std::floor(extent.y() / cell) + 1) * (std::floor(extent.z() / cell) + 1) >
         kMaxCells)
    cell *= 1.5;
  grid.origin = all.min();
  grid.cell = cell;
  for (int a = 0; a < 3; ++a) grid.dims[a] = int(std::floor(extent[a] / cell)) + 1;
  const size_t cells = size_t(grid.dims.x()) * size_t(grid.dims.y()) * size_t(grid.dims.z());
  std::vector<int32_t> count(cells + 1, 0);
  auto for_cells = [&](const Eigen::AlignedBox3d& b, auto&& f) {
    const Eigen::Vector3i lo = grid.cell_of(b.min()), hi = grid.cell_of(b.max());
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) f(grid.index(x, y, z));
  };
  for (const auto& b : boxes) for_cells(b, [&](size_t i) { ++count[i + 1]; });
  for (size_t i = 0; i < cells; ++i) count[i + 1] += count[i];
  grid.offsets = count;
  grid.items.resize(size_t(count[cells]));
  for (size_t item = 0; item < boxes.size(); ++item)
    for_cells(boxes[item], [&](size_t i) { grid.items[size_t(count[i]++)] = int32_t(item); });
  return grid;
}

}  // namespace skelseg
