// Marks and labels on an image: the report's node overlay on the annotated colour
// frames (triangulated nodes with their reprojection errors) and joints on renders.
//
// In : a CV_8UC3 BGR image (drawn on in place), points in pixel coordinates (x right,
//      y down, pixel centres at integers + 0.5, as Intrinsics::project and
//      ScreenProjection::to_pixel give them), each with an RGB colour, a radius (px) and
//      a label (may be empty), options.
// Out: each point as a filled disc with a dark outline; its label beside it (to the
//      right, or to the left when only there it fits in the image) on a light box for
//      legibility. Points outside the image are skipped (labels too). Non-finite
//      coordinates are skipped.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace skelseg {

struct LabelledPoint {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  std::array<uint8_t, 3> color = {255, 64, 64};  // RGB
  double radius = 4;                             // px
  std::string label;
};

struct DrawPointsOptions {
  double font_scale = 0.4;  // cv::FONT_HERSHEY_SIMPLEX scale; 0.4 ~ 9 px tall
  int thickness = 1;        // text and outline, px
};

void draw_labelled_points(cv::Mat& image, const std::vector<LabelledPoint>& points,
                          const DrawPointsOptions& options = {});

}  // namespace skelseg
