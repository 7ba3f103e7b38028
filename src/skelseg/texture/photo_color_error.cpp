#include "skelseg/texture/photo_color_error.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "skelseg/io/decode_png.h"
#include "skelseg/render/render_camera_view.h"

namespace skelseg {

PhotoColorError photo_color_error(const Mesh& mesh, const MeshTexture& texture, const std::vector<TextureView>& views,
                                  double depth_tolerance_m) {
  cv::Mat atlas;
  if (!texture.empty()) cv::cvtColor(decode_png(texture.png, "texture", "png"), atlas, cv::COLOR_BGR2RGB);
  PhotoColorError out;
  out.frame_textured.assign(views.size(), 0);
  out.frame_vertex.assign(views.size(), 0);
  out.frame_pixels.assign(views.size(), 0);
  tbb::parallel_for(size_t(0), views.size(), [&](size_t f) {
    const TextureView& view = views[f];
    const CameraView plain = render_camera_view(mesh.positions, mesh.triangles, view.color_camera, view.mesh_to_color, mesh.colors);
    CameraView textured;
    if (!atlas.empty())
      textured = render_camera_view(mesh.positions, mesh.triangles, view.color_camera, view.mesh_to_color, {},
                                    CameraViewTexture{&texture.corner_uv, atlas});
    const Eigen::Isometry3d color_to_depth = view.mesh_to_depth * view.mesh_to_color.inverse();
    double sum_t = 0, sum_v = 0;
    size_t n = 0;
    for (int y = 1; y + 1 < plain.depth.rows; ++y)
      for (int x = 1; x + 1 < plain.depth.cols; ++x) {
        bool interior = true;
        for (int dy = -1; dy <= 1 && interior; ++dy)
          for (int dx = -1; dx <= 1 && interior; ++dx) interior = plain.triangle.at<int32_t>(y + dy, x + dx) >= 0;
        if (!interior) continue;
        const double z = plain.depth.at<float>(y, x);
        const Eigen::Vector3d p = color_to_depth * view.color_camera.unproject(Eigen::Vector2d(x, y), z);
        Eigen::Vector2d dpx;
        if (!view.depth_camera.project(p, &dpx)) continue;
        const int dx = int(std::lround(dpx.x())), dy = int(std::lround(dpx.y()));
        if (dx < 0 || dy < 0 || dx >= view.depth.cols || dy >= view.depth.rows) continue;
        const uint16_t raw = view.depth.at<uint16_t>(dy, dx);
        if (raw == 0 || std::abs(raw / view.depth_scale - p.z()) > depth_tolerance_m) continue;
        const cv::Vec3b photo = view.color.at<cv::Vec3b>(y, x);
        const cv::Vec3b vc = plain.image.at<cv::Vec3b>(y, x);
        for (int k = 0; k < 3; ++k) sum_v += std::abs(int(vc[k]) - int(photo[k]));
        if (!atlas.empty()) {
          const cv::Vec3b tc = textured.image.at<cv::Vec3b>(y, x);
          for (int k = 0; k < 3; ++k) sum_t += std::abs(int(tc[k]) - int(photo[k]));
        }
        ++n;
      }
    out.frame_pixels[f] = n;
    out.frame_vertex[f] = n ? sum_v / (3.0 * double(n)) : 0;
    out.frame_textured[f] = n ? sum_t / (3.0 * double(n)) : 0;
  });
  double st = 0, sv = 0;
  for (size_t f = 0; f < views.size(); ++f) {
    out.pixels += out.frame_pixels[f];
    st += out.frame_textured[f] * double(out.frame_pixels[f]);
    sv += out.frame_vertex[f] * double(out.frame_pixels[f]);
  }
  if (out.pixels > 0) {
    out.textured = st / double(out.pixels);
    out.vertex = sv / double(out.pixels);
  }
  return out;
}

}  // namespace skelseg
