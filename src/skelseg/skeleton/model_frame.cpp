#include "skelseg/skeleton/model_frame.h"

#include <cmath>

namespace skelseg {

Eigen::Isometry3d world_to_model(const GroundPlane& ground,
                                 const std::vector<Eigen::Vector3d>& node_positions_world) {
  const Eigen::Vector3d y = ground.normal.normalized();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : node_positions_world) centroid += p;
  if (!node_positions_world.empty()) centroid /= static_cast<double>(node_positions_world.size());
  const Eigen::Vector3d origin = centroid - (y.dot(centroid) + ground.offset / ground.normal.norm()) * y;

  int axis = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(y[i]) < std::abs(y[axis])) axis = i;
  const Eigen::Vector3d world_axis = Eigen::Vector3d::Unit(axis);
  const Eigen::Vector3d x = (world_axis - world_axis.dot(y) * y).normalized();
  const Eigen::Vector3d z = x.cross(y);

  Eigen::Matrix3d model_to_world_rotation;
  model_to_world_rotation << x, y, z;
  Eigen::Isometry3d model_to_world = Eigen::Isometry3d::Identity();
  model_to_world.linear() = model_to_world_rotation;
  model_to_world.translation() = origin;
  return model_to_world.inverse();
}

}  // namespace skelseg
