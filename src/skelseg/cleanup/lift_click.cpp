#include "skelseg/cleanup/lift_click.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>

#include "skelseg/core/error.h"
#include "skelseg/core/source_error.h"

namespace skelseg {

Eigen::Vector3d lift_click(const Scan& scan, const Click& click, const cv::Mat& depth,
                           const LiftOptions& options) {
  if (click.frame < 0 || static_cast<size_t>(click.frame) >= scan.frames.size()) {
    throw input_error_at(click.source, "frame " + std::to_string(click.frame) +
                                           " is not in the scan (it has " +
                                           std::to_string(scan.frames.size()) + " frames)");
  }
  const Intrinsics& kd = scan.depth_intrinsics;
  const Intrinsics& kc = scan.color_intrinsics;
  if (depth.type() != CV_16UC1 || depth.cols != kd.width || depth.rows != kd.height) {
    throw InternalError("lift_click: depth image must be CV_16UC1 of the depth intrinsics' size");
  }
  const Eigen::Vector2d target(std::round(click.pixel.x()), std::round(click.pixel.y()));
  const double radius2 = options.search_radius_px * options.search_radius_px;
  const bool registered = scan.depth_to_color.matrix().isIdentity(0.0);
  // Same camera for depth and colour: a depth pixel lands on itself, so only a window
  // around the click can matter. Otherwise any depth pixel may land there.
  const bool same_camera = registered && kd.width == kc.width && kd.height == kc.height &&
                           kd.fx == kc.fx && kd.fy == kc.fy && kd.cx == kc.cx &&
                           kd.cy == kc.cy && kd.distortion == kc.distortion;
  int u0 = 0, u1 = depth.cols - 1, v0 = 0, v1 = depth.rows - 1;
  if (same_camera) {
    const int reach = static_cast<int>(std::ceil(options.search_radius_px)) + 1;
    u0 = std::max(u0, static_cast<int>(target.x()) - reach);
    u1 = std::min(u1, static_cast<int>(target.x()) + reach);
    v0 = std::max(v0, static_cast<int>(target.y()) - reach);
    v1 = std::min(v1, static_cast<int>(target.y()) + reach);
  }

  double cell_depth = std::numeric_limits<double>::infinity();  // z-buffer in the click's cell
  double near_dist2 = std::numeric_limits<double>::infinity(), near_depth = 0;
  for (int v = v0; v <= v1; ++v) {
    const auto* row = depth.ptr<std::uint16_t>(v);
    for (int u = u0; u <= u1; ++u) {
      if (row[u] == 0) continue;
      const double z = row[u] / scan.depth_scale;
      Eigen::Vector3d p = kd.unproject(Eigen::Vector2d(u, v), z);
      if (!registered) p = scan.depth_to_color * p;
      Eigen::Vector2d q;
      if (!kc.project(p, &q)) continue;
      const Eigen::Vector2d off = q - target;
      if (std::abs(off.x()) <= 0.5 && std::abs(off.y()) <= 0.5 && p.z() < cell_depth) {
        cell_depth = p.z();
      }
      const double d2 = (q - click.pixel).squaredNorm();
      if (d2 <= radius2 && (d2 < near_dist2 || (d2 == near_dist2 && p.z() < near_depth))) {
        near_dist2 = d2, near_depth = p.z();
      }
    }
  }
  double z;
  if (std::isfinite(cell_depth)) {
    z = cell_depth;
  } else if (std::isfinite(near_dist2)) {
    z = near_depth;
  } else {
    std::ostringstream s;
    s << "no depth within " << options.search_radius_px << " px of pixel (" << click.pixel.x()
      << ", " << click.pixel.y() << ") in frame " << click.frame
      << "; click where the depth image sees the ground";
    throw input_error_at(click.source, s.str());
  }
  const Eigen::Vector3d in_color = kc.unproject(click.pixel, z);
  return scan.color_camera_to_world(static_cast<size_t>(click.frame)) * in_color;
}

}  // namespace skelseg
