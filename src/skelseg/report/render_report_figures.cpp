#include "skelseg/report/render_report_figures.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <map>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "skelseg/core/error.h"
#include "skelseg/io/load_frame.h"
#include "skelseg/render/bone_palette.h"
#include "skelseg/render/draw_labelled_points.h"
#include "skelseg/io/encode_png.h"
#include "skelseg/render/render_mesh.h"
#include "skelseg/render/voxel_boundary_mesh.h"
#include "skelseg/report/report_html.h"
#include "skelseg/skin/named_poses.h"
#include "skelseg/skin/pose_rig.h"

namespace skelseg {

namespace {

Eigen::AlignedBox3d box_of(const std::vector<Eigen::Vector3f>& points) {
  Eigen::AlignedBox3d box;
  for (const auto& p : points) box.extend(p.cast<double>());
  return box;
}

// The voxels of a dense mask drawn over a render of the mesh (x-ray: they show even
// where the surface hides them), both fitted to the same box.
cv::Mat xray(const MeshRender& base, const VolumeGrid& grid, const std::vector<uint8_t>& mask,
             const Eigen::Isometry3d& world_to_model, const std::array<uint8_t, 3>& rgb, const RenderView& view,
             const RenderOptions& options, size_t* voxels) {
  const SolidIndex set = make_solid_index(grid, mask);
  *voxels = size_t(set.size());
  cv::Mat out = base.image.clone();
  if (set.size() == 0) return out;
  const Mesh cubes = voxel_boundary_mesh(set, world_to_model);
  const std::vector<std::array<uint8_t, 3>> colors(cubes.positions.size(), rgb);
  const MeshRender layer = render_mesh(cubes.positions, cubes.triangles, colors, {}, view, options);
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) {
      if (!std::isfinite(layer.depth.at<float>(y, x))) continue;
      const cv::Vec3b a = out.at<cv::Vec3b>(y, x), b = layer.image.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) out.at<cv::Vec3b>(y, x)[c] = uint8_t((a[c] + 3 * b[c]) / 4);
    }
  return out;
}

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

// The four sections render side by side, and so do the pictures within each (13 renders
// of the whole mesh, 4 colour frames read and 14 PNGs encoded: each its own task, each
// into its own slot, so the page is the same for any thread count).
std::vector<ReportSection> render_report_figures(const ReportFigureInputs& in, const ReportFigureOptions& options) {
  std::vector<ReportSection> sections(4);
  const Mesh& mesh = in.rig.mesh;
  RenderOptions render;
  render.width = render.height = options.image_size;
  const std::vector<std::array<uint8_t, 3>> by_bone = bone_colors(mesh);
  render.fit_box = box_of(mesh.positions);
  render.cull_back_faces = true;  // the mesh's parts are closed and outward (mesh_with_cuts)

  // 1. The mesh by bone.
  auto mesh_by_bone = [&] {
    ReportSection& s = sections[0];
    s.title = "Mesh coloured by bone";
    int parts = 0;
    for (int32_t p : mesh.part) parts = std::max(parts, p + 1);
    s.intro = std::to_string(mesh.positions.size()) + " vertices, " + std::to_string(mesh.triangles.size()) +
              " triangles, " + std::to_string(parts) + " closed part(s); model frame, +Y up.";
    const std::pair<const char*, RenderView> views[] = {
        {"front", front_view()}, {"side (from the toy's left)", side_view()}, {"top", top_view()}};
    s.figures.resize(std::size(views) + 1);
    tbb::parallel_for(size_t(0), std::size(views) + 1, [&](size_t k) {
      if (k == std::size(views)) {
        s.figures[k] = {"bones", "colour of each bone", encode_png(bone_legend(in.skeleton.tree))};
        return;
      }
      const MeshRender r = render_mesh(mesh.positions, mesh.triangles, by_bone, mesh.normals, views[k].second, render);
      s.figures[k] = {views[k].first, "", encode_png(r.image)};
    });
  };

  // 2. Removed and cut voxels, over the mesh in light grey.
  auto removed_voxels = [&] {
    ReportSection& s = sections[1];
    s.title = "Removed and cut voxels";
    s.intro = "Drawn through the surface (x-ray) over the mesh in grey.";
    const VolumeGrid& grid = in.clean.grid;
    if (!(in.colors.grid == grid) || !(in.index.grid == grid))
      throw InternalError("render_report_figures: the volumes' grids differ");
    const std::vector<std::array<uint8_t, 3>> grey(mesh.positions.size(), {205, 205, 205});
    std::vector<uint8_t> ground(grid.count(), 0), artefacts(grid.count(), 0), cut(grid.count(), 0);
    for (int32_t v : in.colors.ground_observed) ground[size_t(v)] = 1;
    for (int32_t v : in.colors.filled_observed_free) artefacts[size_t(v)] = 1;
    for (int32_t id = 0; id < in.index.size(); ++id)
      if (in.segmentation.cut_mask[size_t(id)] != 0) cut[size_t(in.index.dense[size_t(id)])] = 1;
    struct Layer {
      const char* title;
      const std::vector<uint8_t>* mask;
      std::array<uint8_t, 3> rgb;
      RenderView view;
      const char* what;
    };
    const Layer layers[] = {
        {"ground removed", &ground, {150, 100, 50}, side_view(), "observed surface at or below the ground cut"},
        {"interior artefacts removed", &artefacts, {200, 0, 200}, front_view(),
         "seen as free space by some frame, yet unreachable from outside: now solid"},
        {"cuts", &cut, {230, 20, 20}, front_view(), "solid voxels on either side of a cut (bones 3+ apart)"}};
    s.figures.resize(std::size(layers));
    auto draw = [&](size_t k, const MeshRender& base, const RenderOptions& o) {
      const Layer& l = layers[k];
      size_t voxels = 0;
      const cv::Mat image = xray(base, grid, *l.mask, in.world_to_model, l.rgb, l.view, o, &voxels);
      s.figures[k] = {l.title, std::to_string(voxels) + " voxels: " + l.what, encode_png(image)};
    };
    // The floor reaches beyond the toy: its picture fits both. The other two layers share
    // one render of the mesh (front view, fitted to the mesh).
    auto ground_layer = [&] {
      RenderOptions o = render;
      const SolidIndex g = make_solid_index(grid, ground);
      for (int32_t id = 0; id < g.size(); ++id) o.fit_box->extend(in.world_to_model * g.center_world(id));
      draw(0, render_mesh(mesh.positions, mesh.triangles, grey, mesh.normals, layers[0].view, o), o);
    };
    auto front_layers = [&] {
      const MeshRender base = render_mesh(mesh.positions, mesh.triangles, grey, mesh.normals, front_view(), render);
      tbb::parallel_for(size_t(1), std::size(layers), [&](size_t k) { draw(k, base, render); });
    };
    tbb::parallel_invoke(ground_layer, front_layers);
  };

  // 3. Nodes reprojected on the annotated colour frames.
  auto node_frames = [&] {
    ReportSection& s = sections[2];
    s.title = "Nodes on the annotated frames";
    s.intro = "Rings: the clicks. Dots: the triangulated nodes projected back, with that click's "
              "reprojection error.";
    std::map<int, int> clicks_per_frame;
    for (const NodeAnnotation& n : in.annotations.nodes)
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
        rgb = load_color(in.scan, size_t(f));
      } catch (const std::exception& e) {
        shown_figures[shown] = ReportFigure{"frame " + std::to_string(f), std::string("not shown: ") + e.what(), encode_png(cv::Mat(8, 8, CV_8UC3, cv::Scalar(255, 255, 255)))};
        return;
      }
      if (rgb.empty()) return;
      cv::Mat full;
      cv::cvtColor(rgb, full, cv::COLOR_RGB2BGR);
      // Clicks and reprojected nodes in the frame's pixels first, to crop the picture to
      // them (the toy fills a small part of a frame: uncropped, the labels pile up).
      const Eigen::Isometry3d world_to_camera = in.scan.color_camera_to_world(size_t(f)).inverse();
      struct Mark {
        Eigen::Vector2d click, node;
        bool projected;
        size_t node_index;
        std::string label;
      };
      std::vector<Mark> marks;
      Eigen::AlignedBox2d box;
      for (size_t n = 0; n < in.annotations.nodes.size() && n < in.skeleton.nodes.size(); ++n) {
        const NodeAnnotation& a = in.annotations.nodes[n];
        for (size_t c = 0; c < a.clicks.size(); ++c) {
          if (a.clicks[c].frame != f) continue;
          Mark m{a.clicks[c].pixel, Eigen::Vector2d::Zero(), false, n, in.skeleton.nodes[n].name};
          m.projected = in.scan.color_intrinsics.project(world_to_camera * in.skeleton.nodes[n].position, &m.node);
          const auto& errors = in.skeleton.nodes[n].reprojection_px;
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
  };

  // 4. The rig in test poses.
  auto test_poses = [&] {
    ReportSection& s = sections[3];
    s.title = "Test poses";
    s.intro = "Linear blend skinning with the exported weights; node sizes shape these deformations.";
    std::vector<RigPose> poses = {rest_pose(in.rig.joints.size())};
    poses.front().name = "rest (as scanned)";
    for (RigPose& p : named_poses(in.rig.joints)) poses.push_back(std::move(p));
    std::vector<PosedMesh> posed(poses.size());
    tbb::parallel_for(size_t(0), poses.size(), [&](size_t i) { posed[i] = pose_rig(in.rig, poses[i]); });
    Eigen::AlignedBox3d box;
    for (const PosedMesh& p : posed) box.extend(box_of(p.positions));
    RenderOptions o = render;
    o.fit_box = box;
    s.figures.resize(poses.size());
    tbb::parallel_for(size_t(0), poses.size(), [&](size_t i) {
      MeshRender r = render_mesh(posed[i].positions, mesh.triangles, by_bone, posed[i].normals, front_view(), o);
      const std::vector<Eigen::Isometry3d> m = joint_skinning_transforms(in.rig.joints, poses[i]);
      std::vector<LabelledPoint> joints;
      for (size_t j = 0; j < in.rig.joints.size(); ++j) {
        LabelledPoint p;
        p.pixel = r.projection.to_pixel(m[j] * in.rig.joints[j].position);
        p.color = {20, 20, 20};
        p.radius = 2.5;
        joints.push_back(p);
      }
      draw_labelled_points(r.image, joints);
      s.figures[i] = {poses[i].name, "front view", encode_png(r.image)};
    });
  };
  tbb::parallel_invoke(mesh_by_bone, removed_voxels, node_frames, test_poses);
  return sections;
}

}  // namespace skelseg
