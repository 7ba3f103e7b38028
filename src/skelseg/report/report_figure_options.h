// Options of the report's pictures (report.html), shared by the four section renderers
// (render_mesh_views.h, render_removed_voxels.h, render_node_frames.h,
// render_test_poses.h) and their stages (config section "report").
#pragma once

#include <Eigen/Geometry>
#include <vector>

namespace skelseg {

struct ReportFigureOptions {
  int image_size = 480;   // px, width and height of each render
  int node_frames = 4;    // annotated colour frames shown (most clicks first)
  int frame_width = 640;  // px, colour frames are scaled down to at most this width
  // radians about +Y: the model-frame views (front, side, top, the test poses) turn so
  // that "front" shows the toy's front (skeleton/toy_facing_yaw.h). Set by the report's
  // stages from the nodes, not a config option. Default 0: the model frame's +Z.
  double yaw = 0;
};

// The model-frame box of a set of points (m), for fitting renders to it.
inline Eigen::AlignedBox3d points_box(const std::vector<Eigen::Vector3f>& points) {
  Eigen::AlignedBox3d box;
  for (const auto& p : points) box.extend(p.cast<double>());
  return box;
}

}  // namespace skelseg
