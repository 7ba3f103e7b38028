#include "skelseg/synth/paint_marker_board.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace skelseg {

void paint_marker_board(RenderedView& view, const Intrinsics& K, const Eigen::Isometry3d& camera_to_model,
                        const BoardTexture& texture, const Eigen::Isometry3d& board_to_model,
                        int supersample) {
  constexpr double kSlabPaper = 0.9;
  // render_depth's light; the top face's normal is +Y.
  const double shading = 0.35 + 0.65 * Eigen::Vector3d(0.4, 1.0, 0.6).normalized().y();
  const Eigen::Isometry3d model_to_board = board_to_model.inverse();
  const Eigen::Vector3d origin = camera_to_model.translation();
  const int n = std::max(1, supersample);
  tbb::parallel_for(tbb::blocked_range<int>(0, view.height), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      auto* rgb = view.color.ptr<cv::Vec3b>(y);
      for (int x = 0; x < view.width; ++x) {
        if (view.hit[static_cast<size_t>(y) * view.width + x] != kHitSlabTop) continue;
        double sum = 0;
        for (int sy = 0; sy < n; ++sy) {
          for (int sx = 0; sx < n; ++sx) {
            const double u = x - 0.5 + (sx + 0.5) / n, v = y - 0.5 + (sy + 0.5) / n;
            const Eigen::Vector3d d = camera_to_model.linear() * Eigen::Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
            if (d.y() >= 0) {  // a sub-ray that misses the plane (never for a top-face pixel's centre)
              sum += kSlabPaper;
              continue;
            }
            const Eigen::Vector3d p_model = origin + (-origin.y() / d.y()) * d;
            const Eigen::Vector3d p_board = model_to_board * p_model;
            const double r = board_reflectance(texture, p_board.head<2>());
            sum += r == kOffBoard ? kSlabPaper : r;
          }
        }
        const auto c = static_cast<uint8_t>(std::lround(255.0 * std::clamp(sum / (n * n) * shading, 0.0, 1.0)));
        rgb[x] = cv::Vec3b(c, c, c);
      }
    }
  });
}

}  // namespace skelseg
