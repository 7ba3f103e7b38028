#include "skelseg/core/camera.h"

namespace skelseg {

namespace {
// Applies OpenCV's radial-tangential distortion to normalised coordinates.
Eigen::Vector2d distort(const std::vector<double>& d, const Eigen::Vector2d& n) {
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d.size() > 4 ? d[4] : 0.0;
  const double x = n.x(), y = n.y(), r2 = x * x + y * y;
  const double radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}
}  // namespace

bool Intrinsics::project(const Eigen::Vector3d& p, Eigen::Vector2d* pixel) const {
  if (p.z() <= 0) return false;
  Eigen::Vector2d n(p.x() / p.z(), p.y() / p.z());
  if (has_distortion()) n = distort(distortion, n);
  *pixel = {fx * n.x() + cx, fy * n.y() + cy};
  return true;
}

Eigen::Vector3d Intrinsics::unproject(const Eigen::Vector2d& pixel, double depth) const {
  Eigen::Vector2d target((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
  Eigen::Vector2d n = target;
  if (has_distortion()) {
    // Fixed-point undistortion, as OpenCV's undistortPoints does.
    for (int it = 0; it < 20; ++it) n += target - distort(distortion, n);
  }
  return {n.x() * depth, n.y() * depth, depth};
}

}  // namespace skelseg
