#include "skelseg/synth/choose_ground_clicks.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "skelseg/synth/synth_random.h"

namespace skelseg {

std::vector<Click> choose_ground_clicks(const RenderedView& view, const cv::Mat& depth_mm, int frame,
                                        int count, double noise_px, uint64_t key) {
  const int reach = static_cast<int>(std::ceil(3.0 * noise_px * std::sqrt(2.0))) + 1;
  const int w = view.width, h = view.height;
  // Candidates: pixels whose whole neighbourhood sees the top face with depth
  // (an erosion of the "good pixel" mask by the noise's reach).
  cv::Mat good(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      good.at<uint8_t>(y, x) =
          view.hit[static_cast<size_t>(y) * w + x] == kHitSlabTop && depth_mm.at<uint16_t>(y, x) > 0;
  cv::Mat inner;
  cv::erode(good, inner, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * reach + 1, 2 * reach + 1)),
            cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  std::vector<Eigen::Vector2i> candidates;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (inner.at<uint8_t>(y, x)) candidates.emplace_back(x, y);
  SynthRng rng(key);
  // A seeded shuffle, then greedy picks that keep the clicks apart.
  for (size_t i = candidates.size(); i > 1; --i) std::swap(candidates[i - 1], candidates[rng.below(i)]);
  const double min_apart = w / 6.0;
  std::vector<Click> clicks;
  for (const auto& c : candidates) {
    if (static_cast<int>(clicks.size()) >= count) break;
    bool apart = true;
    for (const auto& k : clicks) apart = apart && (k.pixel - c.cast<double>()).norm() >= min_apart;
    if (!apart) continue;
    Click k;
    k.frame = frame;
    // Drawn y first (gcc's order of the former call's arguments; see ring_cameras.cpp).
    const double noise_y = rng.normal_truncated(3.0), noise_x = rng.normal_truncated(3.0);
    k.pixel = c.cast<double>() + noise_px * Eigen::Vector2d(noise_x, noise_y);
    clicks.push_back(k);
  }
  return clicks;
}

}  // namespace skelseg
