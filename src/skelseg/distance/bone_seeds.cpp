#include "skelseg/distance/bone_seeds.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skelseg {
namespace {

double distance_to_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                           const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

}  // namespace

BoneSeeds bone_seeds(const SolidIndex& index, const BoneShape& shape_world) {
  BoneSeeds seeds;
  if (index.size() == 0) return seeds;
  const VolumeGrid& grid = index.grid;

  // The shape's box in voxel coordinates: the grid is rigid, so a sphere of radius r
  // stays a sphere of radius r / voxel_size.
  const Eigen::Vector3d v1 = grid.world_to_voxel(shape_world.c1);
  const Eigen::Vector3d v2 = grid.world_to_voxel(shape_world.c2);
  const double rv1 = shape_world.r1 / grid.voxel_size, rv2 = shape_world.r2 / grid.voxel_size;
  const Eigen::Vector3d lo = (v1.array() - rv1).min(v2.array() - rv2).matrix();
  const Eigen::Vector3d hi = (v1.array() + rv1).max(v2.array() + rv2).matrix();
  Eigen::Vector3i l, u;
  for (int a = 0; a < 3; ++a) {
    l[a] = std::max(0, int(std::floor(lo[a])));
    u[a] = std::min(grid.dims[a] - 1, int(std::ceil(hi[a])));
  }
  if ((l.array() <= u.array()).all()) {
    for (int k = l.z(); k <= u.z(); ++k)
      for (int j = l.y(); j <= u.y(); ++j) {
        const int64_t first = int64_t(grid.index(l.x(), j, k));
        const int64_t last = int64_t(grid.index(u.x(), j, k));
        auto it = std::lower_bound(index.dense.begin(), index.dense.end(), first);
        for (; it != index.dense.end() && *it <= last; ++it) {
          const auto s = static_cast<int32_t>(it - index.dense.begin());
          if (shape_world.contains(index.center_world(s))) seeds.voxels.push_back(s);
        }
      }
  }
  if (!seeds.voxels.empty()) return seeds;  // rows visited in increasing dense order

  seeds.fallback = true;
  double best = std::numeric_limits<double>::infinity();
  int32_t best_id = 0;
  for (int32_t s = 0; s < index.size(); ++s) {
    const double d = distance_to_segment(index.center_world(s), shape_world.c1, shape_world.c2);
    if (d < best) {
      best = d;
      best_id = s;
    }
  }
  seeds.voxels.push_back(best_id);
  return seeds;
}

}  // namespace skelseg
