#include "skelseg/texture/load_texture_views.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "skelseg/io/load_frame.h"

namespace skelseg {

namespace {

// How sharp a photo is: the variance of its Laplacian (a blurred frame has little).
double laplacian_variance(const cv::Mat& rgb) {
  cv::Mat gray, lap;
  cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
  cv::Laplacian(gray, lap, CV_32F);
  cv::Scalar mean, dev;
  cv::meanStdDev(lap, mean, dev);
  return dev[0] * dev[0];
}

}  // namespace

std::vector<TextureView> load_texture_views(const Scan& scan, const Eigen::Isometry3d& world_to_model, size_t max_frames,
                                            std::vector<size_t>* frame_index) {
  std::vector<size_t> with_color;
  for (size_t f = 0; f < scan.frames.size(); ++f)
    if (!scan.frames[f].color.empty()) with_color.push_back(f);
  std::vector<size_t> chosen;
  const size_t count = std::min(std::max<size_t>(max_frames, 1), with_color.size());
  for (size_t i = 0; i < count; ++i) chosen.push_back(with_color[i * with_color.size() / count]);
  if (frame_index) *frame_index = chosen;
  const Eigen::Isometry3d model_to_world = world_to_model.inverse();
  std::vector<TextureView> views(chosen.size());
  std::vector<double> sharp(chosen.size(), 0);
  tbb::parallel_for(size_t(0), chosen.size(), [&](size_t i) {
    const size_t f = chosen[i];
    TextureView& v = views[i];
    v.color = load_color(scan, f);
    v.depth = load_depth(scan, f);
    v.depth_scale = scan.depth_scale;
    v.color_camera = scan.color_intrinsics;
    v.depth_camera = scan.depth_intrinsics;
    v.mesh_to_color = scan.color_camera_to_world(f).inverse() * model_to_world;
    v.mesh_to_depth = scan.frames[f].camera_to_world.inverse() * model_to_world;
    sharp[i] = laplacian_variance(v.color);
  });
  const double sharpest = sharp.empty() ? 0 : *std::max_element(sharp.begin(), sharp.end());
  for (size_t i = 0; i < views.size(); ++i)
    views[i].sharpness = sharpest > 0 ? std::max(0.05, std::sqrt(sharp[i] / sharpest)) : 1.0;
  return views;
}

}  // namespace skelseg
