#include "skelseg/cleanup/model_aligned_grid.h"

#include <cmath>
#include <sstream>

#include "skelseg/core/error.h"

namespace skelseg {

ModelAlignedGrid model_aligned_grid(const VolumeGrid& grid, const Eigen::Isometry3d& world_to_model,
                                    double tolerance) {
  const Eigen::Isometry3d grid_to_model = world_to_model * grid.grid_to_world;
  const Eigen::Vector3d up = grid_to_model.linear() * Eigen::Vector3d::UnitY();
  const double misalignment = (up - Eigen::Vector3d::UnitY()).norm();
  if (!(misalignment <= tolerance)) {
    std::ostringstream m;
    m << "the grid's y axis is not the model frame's up (it maps to (" << up.x() << ", " << up.y()
      << ", " << up.z() << ") in the model frame); the cleanup needs a grid aligned with the model frame";
    throw InputError("tsdf volume", "grid_to_world", m.str());
  }
  if (!(grid.voxel_size > 0) || grid.dims.minCoeff() <= 0) {
    throw InputError("tsdf volume", "grid", "empty grid or non-positive voxel size");
  }
  ModelAlignedGrid a;
  a.bottom_y = grid_to_model.translation().y();
  a.voxel_size = grid.voxel_size;
  return a;
}

}  // namespace skelseg
