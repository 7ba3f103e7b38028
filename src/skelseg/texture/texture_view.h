// One scan frame as the texture stage sees it: the colour photo and the depth map with
// both cameras' poses relative to the mesh.
//
// color: CV_8UC3, RGB, of size color_camera; depth: CV_16UC1 as stored (value /
// depth_scale = m, 0 = no data), of size depth_camera. The poses map the mesh's frame
// (the model frame, m) into each camera's frame (OpenCV axes). sharpness: the frame's
// weight for being sharp, in (0, 1] (1 = the sharpest frame of the scan).
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "skelseg/core/camera.h"

namespace skelseg {

struct TextureView {
  cv::Mat color;
  cv::Mat depth;
  double depth_scale = 1000.0;
  Intrinsics color_camera, depth_camera;
  Eigen::Isometry3d mesh_to_color = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d mesh_to_depth = Eigen::Isometry3d::Identity();
  double sharpness = 1.0;
};

}  // namespace skelseg
