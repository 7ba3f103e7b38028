#include "skelseg/report/render_texture_views.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "skelseg/io/decode_png.h"
#include "skelseg/io/encode_png.h"
#include "skelseg/render/render_camera_view.h"
#include "skelseg/texture/load_texture_views.h"

namespace skelseg {

namespace {

// A BGR copy of an RGB image region, scaled to `height` pixels.
cv::Mat panel(const cv::Mat& rgb, const cv::Rect& crop, int height) {
  cv::Mat bgr, scaled;
  cv::cvtColor(rgb(crop), bgr, cv::COLOR_RGB2BGR);
  const double s = double(height) / crop.height;
  cv::resize(bgr, scaled, cv::Size(std::max(1, int(crop.width * s + 0.5)), height), 0, 0,
             s >= 1 ? cv::INTER_NEAREST : cv::INTER_AREA);
  return scaled;
}

}  // namespace

TextureReport render_texture_views(const Scan& scan, const Rig& rig, const Eigen::Isometry3d& world_to_model,
                                   double depth_tolerance_m, size_t frames, const ReportFigureOptions& options) {
  TextureReport out;
  out.section.title = "Texture";
  std::vector<size_t> index;
  const std::vector<TextureView> views = load_texture_views(scan, world_to_model, frames, &index);
  out.frames_measured = views.size();
  if (views.empty()) {
    out.section.intro = "The scan has no colour frames: the rig has no texture and no colours to compare.";
    return out;
  }
  const Mesh& mesh = rig.mesh;
  out.error = photo_color_error(mesh, rig.texture, views, depth_tolerance_m);
  const bool textured = !rig.texture.empty();
  out.section.intro =
      (textured ? "The mesh rendered from " + std::to_string(views.size()) +
                      " of the scan's cameras with its baked texture differs from the photos by " +
                      format_fixed(out.error.textured, 1) + " and with its vertex colours by " +
                      format_fixed(out.error.vertex, 1)
                : "No texture was baked (texture.enabled is false, or the run gave none). The mesh rendered from " +
                      std::to_string(views.size()) + " of the scan's cameras with its vertex colours differs from the photos by " +
                      format_fixed(out.error.vertex, 1)) +
      " (mean absolute difference per channel, 0-255, over " + std::to_string(out.error.pixels) +
      " toy pixels: drawn, away from the silhouette, and where the depth map agrees).";
  cv::Mat atlas;
  if (textured) cv::cvtColor(decode_png(rig.texture.png, "texture", "png"), atlas, cv::COLOR_BGR2RGB);
  const size_t shown = std::min<size_t>(3, views.size());
  for (size_t i = 0; i < shown; ++i) {
    const size_t v = i * views.size() / shown;
    const TextureView& view = views[v];
    const CameraView plain = render_camera_view(mesh.positions, mesh.triangles, view.color_camera, view.mesh_to_color, mesh.colors);
    cv::Mat drawn = plain.triangle >= 0;
    cv::Rect box = cv::boundingRect(drawn);
    if (box.area() == 0) continue;
    box.x = std::max(0, box.x - 8);
    box.y = std::max(0, box.y - 8);
    box.width = std::min(drawn.cols - box.x, box.width + 16);
    box.height = std::min(drawn.rows - box.y, box.height + 16);
    std::vector<cv::Mat> panels = {panel(view.color, box, options.image_size)};
    if (textured) {
      const CameraView tex = render_camera_view(mesh.positions, mesh.triangles, view.color_camera, view.mesh_to_color, {},
                                                CameraViewTexture{&rig.texture.corner_uv, atlas});
      panels.push_back(panel(tex.image, box, options.image_size));
    }
    panels.push_back(panel(plain.image, box, options.image_size));
    cv::Mat row;
    cv::hconcat(panels, row);
    const size_t f = index[v];
    out.section.figures.push_back(
        {"Frame " + std::to_string(f),
         std::string(textured ? "Photo | texture | vertex colours" : "Photo | vertex colours") + ", from frame " +
             std::to_string(f) + "'s camera: texture " + format_fixed(out.error.frame_textured[v], 1) + ", vertex colours " +
             format_fixed(out.error.frame_vertex[v], 1) + " per channel.",
         encode_png(row)});
  }
  if (textured) {
    cv::Mat small, bgr;
    cv::resize(atlas, small, cv::Size(options.image_size, options.image_size), 0, 0, cv::INTER_AREA);
    cv::cvtColor(small, bgr, cv::COLOR_RGB2BGR);
    out.section.figures.push_back({"Atlas", "The texture atlas (" + std::to_string(rig.texture.width) + " x " +
                                                std::to_string(rig.texture.height) + " texels), scaled down.",
                                   encode_png(bgr)});
  }
  return out;
}

}  // namespace skelseg
