#include "skelseg/distance/estimate_node_radius.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace skelseg {

double estimate_node_radius(const VolumeGrid& grid, const std::vector<uint8_t>& solid,
                            const Eigen::Vector3d& node_world, const NodeRadiusOptions& options) {
  if (solid.size() != grid.count())
    throw std::invalid_argument("estimate_node_radius: the mask has " +
                                std::to_string(solid.size()) + " voxels, the grid " +
                                std::to_string(grid.count()));
  const double h = grid.voxel_size;
  const Eigen::Vector3d p = grid.world_to_voxel(node_world);  // voxel units
  const Eigen::Vector3i c(int(std::lround(p.x())), int(std::lround(p.y())), int(std::lround(p.z())));
  auto non_solid = [&](int i, int j, int k) {
    if (i < 0 || j < 0 || k < 0 || i >= grid.dims.x() || j >= grid.dims.y() || k >= grid.dims.z())
      return true;
    return solid[grid.index(i, j, k)] == 0;
  };
  const double max_search = options.max_search_m / h;  // voxels
  double best2 = std::numeric_limits<double>::infinity();
  // Shells of growing Chebyshev radius m around the nearest voxel c: every voxel of
  // shell m is at least m - 1/2 voxels from p (|p - c|_inf <= 1/2), so once that
  // bound passes the best distance found, no farther shell can beat it.
  for (int m = 0;; ++m) {
    const double bound = std::max(0.0, m - 0.5);
    if (bound * bound >= best2 || bound > max_search) break;
    for (int dk = -m; dk <= m; ++dk)
      for (int dj = -m; dj <= m; ++dj) {
        const bool face = std::abs(dk) == m || std::abs(dj) == m;
        const int step = face ? 1 : 2 * m;  // inner rows: only the two x ends are on the shell
        for (int di = -m; di <= m; di += std::max(step, 1)) {
          const int i = c.x() + di, j = c.y() + dj, k = c.z() + dk;
          if (!non_solid(i, j, k)) continue;
          const double d2 = (Eigen::Vector3d(i, j, k) - p).squaredNorm();
          best2 = std::min(best2, d2);
        }
      }
  }
  if (!std::isfinite(best2)) return options.max_search_m;
  const double d = std::sqrt(best2);
  return std::max(0.5 * h, options.scale * d * h);
}

}  // namespace skelseg
