#include "skelseg/report/render_node_frames.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <map>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "skelseg/io/encode_png.h"
#include "skelseg/io/load_frame.h"
#include "skelseg/render/bone_palette.h"
#include "skelseg/render/draw_labelled_points.h"

namespace skelseg {

// Each frame is its own task, into its own slot: the section is the same for any thread
// count.
ReportSection render_node_frames(const Scan& scan, const Annotations& annotations, const Skeleton3d& skeleton,
                                 const ReportFigureOptions& options) {
  ReportSection s;
  s.title = "Nodes on the annotated frames";
  s.intro = "Rings: the clicks. Dots: the triangulated nodes projected back, with that click's "
            "reprojection error.";
  std::map<int, int> clicks_per_frame;
  for (const NodeAnnotation& n : annotations.nodes)
    for (const Click& c : n.clicks) ++clicks_per_frame[c.frame];
  std::vector<std::pair<int, int>> frames;  // (-clicks, frame): most clicks first, then lowest frame
  for (const auto& [f, count] : clicks_per_frame) frames.push_back({-count, f});
  std::sort(frames.begin(), frames.end());
  if (frames.empty()) s.intro = "No node was clicked: every node position was given.";
  const size_t shown_frames = std::min(frames.size(), size_t(std::max(0, options.node_frames)));
  std::vector<std::optional<ReportFigure>> shown_figures(shown_frames);
  tbb::parallel_for(size_t(0), shown_frames, [&](size_t shown) {
    const int f = frames[shown].second;
    cv::Mat rgb;
    try {
      rgb = load_color(scan, size_t(f));
    } catch (const std::exception& e) {
      shown_figures[shown] = ReportFigure{"frame " + std::to_string(f), std::string("not shown: ") + e.what(), encode_png(cv::Mat(8, 8, CV_8UC3, cv::Scalar(255, 255, 255)))};
      return;
    }
    if (rgb.empty()) return;
    cv::Mat full;
    cv::cvtColor(rgb, full, cv::COLOR_RGB2BGR);
    // Clicks and reprojected nodes in the frame's pixels first, to crop the picture to
    // them (the toy fills a small part of a frame: uncropped, the labels pile up).
    const Eigen::Isometry3d world_to_camera = scan.color_camera_to_world(size_t(f)).inverse();
    struct Mark {
      Eigen::Vector2d click, node;
      bool projected;
      size_t node_index;
      std::string label;
    };
    std::vector<Mark> marks;
    Eigen::AlignedBox2d box;
    for (size_t n = 0; n < annotations.nodes.size() && n < skeleton.nodes.size(); ++n) {
      const NodeAnnotation& a = annotations.nodes[n];
      for (size_t c = 0; c < a.clicks.size(); ++c) {
        if (a.clicks[c].frame != f) continue;
        Mark m{a.clicks[c].pixel, Eigen::Vector2d::Zero(), false, n, skeleton.nodes[n].name};
        m.projected = scan.color_intrinsics.project(world_to_camera * skeleton.nodes[n].position, &m.node);
        const auto& errors = skeleton.nodes[n].reprojection_px;
        if (c < errors.size()) m.label += " " + format_fixed(errors[c], 1) + " px";
        box.extend(m.click);
        if (m.projected) box.extend(m.node);
        marks.push_back(m);
      }
    }
    const double margin = 40 + 0.3 * box.sizes().maxCoeff();
    const int x0 = std::clamp(int(box.min().x() - margin), 0, full.cols - 1);
    const int y0 = std::clamp(int(box.min().y() - margin), 0, full.rows - 1);
    const int x1 = std::clamp(int(box.max().x() + margin), x0 + 1, full.cols);
    const int y1 = std::clamp(int(box.max().y() + margin), y0 + 1, full.rows);
    const cv::Mat crop = full(cv::Rect(x0, y0, x1 - x0, y1 - y0));
    const double scale = std::min(2.5, double(options.frame_width) / crop.cols);
    cv::Mat image;
    cv::resize(crop, image, cv::Size(), scale, scale, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    const Eigen::Vector2d origin(x0, y0);
    std::vector<LabelledPoint> points;
    for (const Mark& m : marks) {
      const Eigen::Vector2d click = (m.click - origin) * scale;
      cv::circle(image, cv::Point2d(click.x() - 0.5, click.y() - 0.5), 7, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
      cv::circle(image, cv::Point2d(click.x() - 0.5, click.y() - 0.5), 7, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      if (!m.projected) continue;
      LabelledPoint p;
      p.pixel = (m.node - origin) * scale;
      p.color = bone_palette(int(m.node_index));
      p.radius = 3;
      p.label = m.label;
      points.push_back(p);
    }
    draw_labelled_points(image, points);
    shown_figures[shown] = ReportFigure{"frame " + std::to_string(f), std::to_string(-frames[shown].first) + " clicks",
                                        encode_png(image)};
  });
  for (auto& figure : shown_figures)
    if (figure) s.figures.push_back(std::move(*figure));
  return s;
}

}  // namespace skelseg
