#include "skelseg/render/render_camera_view.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace skelseg {

Eigen::Vector3f sample_bilinear(const cv::Mat& rgb, double x, double y) {
  x = std::clamp(x, 0.0, double(rgb.cols - 1));
  y = std::clamp(y, 0.0, double(rgb.rows - 1));
  const int x0 = std::min(int(x), rgb.cols - 2 < 0 ? 0 : rgb.cols - 2);
  const int y0 = std::min(int(y), rgb.rows - 2 < 0 ? 0 : rgb.rows - 2);
  const int x1 = std::min(x0 + 1, rgb.cols - 1), y1 = std::min(y0 + 1, rgb.rows - 1);
  const float fx = float(x - x0), fy = float(y - y0);
  auto at = [&](int yy, int xx) {
    const cv::Vec3b& p = rgb.at<cv::Vec3b>(yy, xx);
    return Eigen::Vector3f(p[0], p[1], p[2]);
  };
  return (1 - fy) * ((1 - fx) * at(y0, x0) + fx * at(y0, x1)) + fy * ((1 - fx) * at(y1, x0) + fx * at(y1, x1));
}

CameraView render_camera_view(const std::vector<Eigen::Vector3f>& positions,
                              const std::vector<std::array<int32_t, 3>>& triangles,
                              const Intrinsics& camera, const Eigen::Isometry3d& mesh_to_camera,
                              const std::vector<std::array<uint8_t, 3>>& colors,
                              const CameraViewTexture& texture, double near_m) {
  if (!colors.empty() && colors.size() != positions.size())
    throw std::invalid_argument("render_camera_view: colours not parallel to the positions");
  const bool textured = texture.corner_uv != nullptr && !texture.image.empty();
  if (textured && texture.corner_uv->size() != triangles.size())
    throw std::invalid_argument("render_camera_view: UVs not parallel to the triangles");
  if (textured && texture.image.type() != CV_8UC3)
    throw std::invalid_argument("render_camera_view: the texture is not CV_8UC3");
  const int W = camera.width, H = camera.height;
  CameraView view;
  view.depth = cv::Mat(H, W, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
  view.triangle = cv::Mat(H, W, CV_32SC1, cv::Scalar(-1));
  const bool shade = textured || !colors.empty();
  if (shade) view.image = cv::Mat(H, W, CV_8UC3, cv::Scalar(0, 0, 0));
  // Vertices projected once: pixel and camera z (z <= near marks "behind").
  std::vector<Eigen::Vector2d> pixel(positions.size());
  std::vector<double> z(positions.size());
  for (size_t v = 0; v < positions.size(); ++v) {
    const Eigen::Vector3d p = mesh_to_camera * positions[v].cast<double>();
    z[v] = p.z();
    if (p.z() <= near_m || !camera.project(p, &pixel[v])) z[v] = -1;
  }
  const size_t n = positions.size();
  for (size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    for (int32_t v : tri)
      if (v < 0 || size_t(v) >= n) throw std::invalid_argument("render_camera_view: a triangle index is out of range");
    if (z[size_t(tri[0])] <= 0 || z[size_t(tri[1])] <= 0 || z[size_t(tri[2])] <= 0) continue;
    const Eigen::Vector2d a = pixel[size_t(tri[0])], b = pixel[size_t(tri[1])], c = pixel[size_t(tri[2])];
    const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (area == 0 || !std::isfinite(area)) continue;
    const int x0 = std::max(0, int(std::ceil(std::min({a.x(), b.x(), c.x()}))));
    const int x1 = std::min(W - 1, int(std::floor(std::max({a.x(), b.x(), c.x()}))));
    const int y0 = std::max(0, int(std::ceil(std::min({a.y(), b.y(), c.y()}))));
    const int y1 = std::min(H - 1, int(std::floor(std::max({a.y(), b.y(), c.y()}))));
    if (x0 > x1 || y0 > y1) continue;
    const double iz0 = 1 / z[size_t(tri[0])], iz1 = 1 / z[size_t(tri[1])], iz2 = 1 / z[size_t(tri[2])];
    for (int y = y0; y <= y1; ++y) {
      float* depth_row = view.depth.ptr<float>(y);
      int32_t* id_row = view.triangle.ptr<int32_t>(y);
      for (int x = x0; x <= x1; ++x) {
        // Barycentric weights of the pixel centre, signed by the triangle's winding.
        const double w0 = ((b.x() - x) * (c.y() - y) - (b.y() - y) * (c.x() - x)) / area;
        const double w1 = ((c.x() - x) * (a.y() - y) - (c.y() - y) * (a.x() - x)) / area;
        const double w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double inv_z = w0 * iz0 + w1 * iz1 + w2 * iz2;
        const float depth = float(1 / inv_z);
        if (!(depth < depth_row[x])) continue;
        depth_row[x] = depth;
        id_row[x] = int32_t(t);
        if (!shade) continue;
        // Perspective-correct weights for the attributes.
        const double p0 = w0 * iz0 / inv_z, p1 = w1 * iz1 / inv_z, p2 = 1 - p0 - p1;
        Eigen::Vector3f rgb;
        if (textured) {
          const auto& uv = (*texture.corner_uv)[t];
          const Eigen::Vector2f st = float(p0) * uv[0] + float(p1) * uv[1] + float(p2) * uv[2];
          rgb = sample_bilinear(texture.image, double(st.x()) * texture.image.cols - 0.5,
                                double(st.y()) * texture.image.rows - 0.5);
        } else {
          auto col = [&](int k) {
            const auto& q = colors[size_t(tri[size_t(k)])];
            return Eigen::Vector3f(q[0], q[1], q[2]);
          };
          rgb = float(p0) * col(0) + float(p1) * col(1) + float(p2) * col(2);
        }
        cv::Vec3b& out = view.image.at<cv::Vec3b>(y, x);
        for (int k = 0; k < 3; ++k) out[k] = uint8_t(std::clamp(std::lround(rgb[k]), 0l, 255l));
      }
    }
  }
  return view;
}

}  // namespace skelseg
