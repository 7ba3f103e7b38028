#include "skelseg/render/draw_labelled_points.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace skelseg {

void draw_labelled_points(cv::Mat& image, const std::vector<LabelledPoint>& points,
                          const DrawPointsOptions& options) {
  if (image.empty() || image.type() != CV_8UC3)
    throw std::invalid_argument("draw_labelled_points: needs a CV_8UC3 image");
  // OpenCV draws at integer pixel centres; fixed point (4 fractional bits) keeps sub-pixel
  // positions.
  constexpr int kShift = 4;
  constexpr double kOne = 1 << kShift;
  for (const LabelledPoint& pt : points) {
    const Eigen::Vector2d c = pt.pixel - Eigen::Vector2d(0.5, 0.5);
    if (!std::isfinite(c.x()) || !std::isfinite(c.y())) continue;
    if (c.x() < -0.5 || c.y() < -0.5 || c.x() > image.cols - 0.5 || c.y() > image.rows - 0.5) continue;
    const cv::Point centre(int(std::lround(c.x() * kOne)), int(std::lround(c.y() * kOne)));
    const int radius = std::max(1, int(std::lround(pt.radius * kOne)));
    const cv::Scalar bgr(pt.color[2], pt.color[1], pt.color[0]);
    cv::circle(image, centre, radius, bgr, cv::FILLED, cv::LINE_AA, kShift);
    cv::circle(image, centre, radius, cv::Scalar(30, 30, 30), options.thickness, cv::LINE_AA, kShift);
    if (pt.label.empty()) continue;
    int baseline = 0;
    const cv::Size size = cv::getTextSize(pt.label, cv::FONT_HERSHEY_SIMPLEX, options.font_scale,
                                          options.thickness, &baseline);
    const int gap = int(std::ceil(pt.radius)) + 3;
    int x = int(std::lround(c.x())) + gap;
    const int left_x = int(std::lround(c.x())) - gap - size.width;
    if (x + size.width >= image.cols && left_x >= 0) x = left_x;
    const int y = int(std::lround(c.y())) + size.height / 2;
    cv::rectangle(image, cv::Point(x - 1, y - size.height - 1), cv::Point(x + size.width + 1, y + baseline),
                  cv::Scalar(245, 245, 245), cv::FILLED);
    cv::putText(image, pt.label, cv::Point(x, y), cv::FONT_HERSHEY_SIMPLEX, options.font_scale,
                cv::Scalar(20, 20, 20), options.thickness, cv::LINE_AA);
  }
}

}  // namespace skelseg
