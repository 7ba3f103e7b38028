#include "skelseg/report/render_mesh_views.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <iterator>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>

#include "skelseg/io/encode_png.h"
#include "skelseg/render/bone_palette.h"
#include "skelseg/render/render_mesh.h"

namespace skelseg {

namespace {

cv::Mat bone_legend(const SkeletonTree& tree) {
  const auto bones = tree.bones();
  const int row = 18;
  cv::Mat image(std::max(1, int(bones.size())) * row + 8, 260, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t b = 0; b < bones.size(); ++b) {
    const auto rgb = bone_palette(int(b));
    const int y = 4 + int(b) * row;
    cv::rectangle(image, {6, y + 2}, {22, y + row - 4}, cv::Scalar(rgb[2], rgb[1], rgb[0]), cv::FILLED);
    cv::putText(image, tree.bone_name(bones[b]), {30, y + row - 5}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
                cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
  }
  return image;
}

}  // namespace

// Each picture is its own task, into its own slot: the section is the same for any
// thread count.
ReportSection render_mesh_views(const Mesh& mesh, const SkeletonTree& tree, const ReportFigureOptions& options) {
  ReportSection s;
  RenderOptions render;
  render.width = render.height = options.image_size;
  render.fit_box = points_box(mesh.positions);
  render.cull_back_faces = true;  // the mesh's parts are closed and outward (mesh_with_cuts)
  const std::vector<std::array<uint8_t, 3>> by_bone = bone_colors(mesh);
  s.title = "Mesh coloured by bone";
  int parts = 0;
  for (int32_t p : mesh.part) parts = std::max(parts, p + 1);
  s.intro = std::to_string(mesh.positions.size()) + " vertices, " + std::to_string(mesh.triangles.size()) +
            " triangles, " + std::to_string(parts) + " closed part(s); model frame, +Y up.";
  const std::pair<const char*, RenderView> views[] = {
      {"front", turned(front_view(), options.yaw)},
      {"side (from the toy's left)", turned(side_view(), options.yaw)},
      {"top", turned(top_view(), options.yaw)}};
  s.figures.resize(std::size(views) + 1);
  tbb::parallel_for(size_t(0), std::size(views) + 1, [&](size_t k) {
    if (k == std::size(views)) {
      s.figures[k] = {"bones", "colour of each bone", encode_png(bone_legend(tree))};
      return;
    }
    const MeshRender r = render_mesh(mesh.positions, mesh.triangles, by_bone, mesh.normals, views[k].second, render);
    s.figures[k] = {views[k].first, "", encode_png(r.image)};
  });
  return s;
}

}  // namespace skelseg
