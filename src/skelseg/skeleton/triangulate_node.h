// Triangulates a skeleton node from its clicks in two or more colour frames
// (paper 4.2: nodes clicked in two views, 3D from epipolar geometry).
//
// In : the node (clicks: frame + colour pixel; source for errors), the scan
//      (colour camera of a frame = scan.color_camera_to_world(frame), intrinsics =
//      scan.color_intrinsics, distortion undone through Intrinsics::unproject), options.
// Out: TriangulatedNode: world position (m) and, per click in order, the reprojection
//      error (px) of that position through the distorted colour camera model.
// Method: linear DLT over all views on undistorted normalised coordinates (rows
//   scaled to unit norm), then Levenberg-Marquardt on the pixel reprojection error
//   (numeric Jacobian of Intrinsics::project, so distortion is modelled exactly).
// Errors (InputError at NodeAnnotation.source): fewer than 2 clicks or clicks in one
//   frame only; rays whose largest pairwise angle is below options.min_ray_angle_deg
//   ("nearly parallel"); a solution behind (or within min_depth of) a camera;
//   a click frame outside the scan.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "skelseg/core/annotations.h"
#include "skelseg/core/scan.h"

namespace skelseg {

struct TriangulationOptions {
  double min_ray_angle_deg = 3.0;  // below this the depth is ill-determined (1 px ~ cm)
  double min_depth = 0.01;         // m in front of every camera
  int max_iterations = 30;         // Levenberg-Marquardt iterations
};

struct TriangulatedNode {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world, m
  std::vector<double> reprojection_px;                 // per click, in click order
};

TriangulatedNode triangulate_node(const NodeAnnotation& node, const Scan& scan,
                                  const TriangulationOptions& options = {});

}  // namespace skelseg
