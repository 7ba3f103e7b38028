// Pinhole camera intrinsics (OpenCV model: x right, y down, z forward; pixel (0,0)
// is the centre of the top-left pixel) with optional OpenCV distortion k1 k2 p1 p2 k3.
//
// project  : camera-frame point (m) -> pixel; false when behind the camera.
// unproject: pixel + depth along z (m) -> camera-frame point (m).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace skelseg {

struct Intrinsics {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::vector<double> distortion;  // empty, or k1 k2 p1 p2 k3

  bool has_distortion() const { return !distortion.empty(); }
  bool project(const Eigen::Vector3d& p_cam, Eigen::Vector2d* pixel) const;
  Eigen::Vector3d unproject(const Eigen::Vector2d& pixel, double depth) const;
  bool contains(const Eigen::Vector2d& pixel) const {
    return pixel.x() >= -0.5 && pixel.y() >= -0.5 && pixel.x() < width - 0.5 &&
           pixel.y() < height - 0.5;
  }
};

}  // namespace skelseg
