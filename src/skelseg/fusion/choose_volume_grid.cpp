#include "skelseg/fusion/choose_volume_grid.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "skelseg/core/error.h"

namespace skelseg {

namespace {

VolumeGrid cube(const Eigen::Vector3d& min_corner, double size, int resolution,
                const std::string& source, const std::string& field_prefix) {
  if (!(size > 0) || !std::isfinite(size))
    throw InputError(source, field_prefix + "size",
                     "expected a positive number (m), got " + std::to_string(size));
  if (resolution < 1 || resolution > 2048)
    throw InputError(source, field_prefix + "resolution",
                     "expected an integer in [1, 2048], got " + std::to_string(resolution));
  if (!min_corner.allFinite())
    throw InputError(source, field_prefix + "origin", "expected three finite numbers (m)");
  VolumeGrid grid;
  grid.grid_to_world = Eigen::Isometry3d::Identity();
  grid.grid_to_world.translation() = min_corner;
  grid.voxel_size = size / resolution;
  grid.dims = Eigen::Vector3i::Constant(resolution);
  return grid;
}

}  // namespace

VolumeGrid choose_volume_grid(const VolumeHint& hint, const std::string& source) {
  return cube(hint.origin, hint.size, hint.resolution, source, "/volume/");
}

VolumeGrid choose_volume_grid(const VolumeConfig& config,
                              const std::vector<Eigen::Isometry3d>& camera_to_world,
                              const std::string& source) {
  if (config.origin) return cube(*config.origin, config.size_m, config.resolution, source, "volume.");
  const Eigen::Vector3d centre = closest_point_to_optical_axes(camera_to_world, source);
  return cube(centre - Eigen::Vector3d::Constant(config.size_m / 2), config.size_m,
              config.resolution, source, "volume.");
}

Eigen::Vector3d closest_point_to_optical_axes(const std::vector<Eigen::Isometry3d>& camera_to_world,
                                              const std::string& source) {
  if (camera_to_world.empty())
    throw InputError(source, "frames", "no cameras to centre the volume on; give volume.origin");
  // Normal equations: sum (I - a a^T) p = sum (I - a a^T) o.
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const Eigen::Isometry3d& pose : camera_to_world) {
    const Eigen::Vector3d axis = pose.linear().col(2).normalized();
    const Eigen::Matrix3d projector = Eigen::Matrix3d::Identity() - axis * axis.transpose();
    normal += projector;
    rhs += projector * pose.translation();
  }
  // The point is undefined along a direction that every axis follows (one camera, or
  // parallel cameras): demand that the smallest eigenvalue carries real information.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(normal);
  const double smallest = eigen.eigenvalues()(0), largest = eigen.eigenvalues()(2);
  if (!(smallest > 1e-3 * largest))
    throw InputError(source, "frames",
                     "cannot auto-centre the volume: the cameras' optical axes are (nearly) "
                     "parallel; give volume.origin");
  const Eigen::Vector3d centre = eigen.eigenvectors() *
                                 (eigen.eigenvectors().transpose() * rhs)
                                     .cwiseQuotient(eigen.eigenvalues());
  size_t behind = 0;
  for (const Eigen::Isometry3d& pose : camera_to_world)
    if ((pose.inverse() * centre).z() <= 0) ++behind;
  if (2 * behind > camera_to_world.size())
    throw InputError(source, "frames",
                     "cannot auto-centre the volume: the point closest to the optical axes lies "
                     "behind " + std::to_string(behind) + " of " +
                         std::to_string(camera_to_world.size()) + " cameras; give volume.origin");
  return centre;
}

}  // namespace skelseg
