// A small software rasteriser for the report's pictures: an orthographic view of a
// triangle mesh with per-vertex colours, a z-buffer and Lambert shading.
//
// In : positions (model frame, m: rest or posed), CCW triangles, per-vertex RGB colours
//      (a bone palette or the fused colour; empty = light grey), optional per-vertex unit
//      normals (empty = flat shading by face normal), a view (direction the camera looks
//      along, screen-up hint), options.
// Out: MeshRender: a CV_8UC3 image in OpenCV's BGR order (ready for encode_png), a
//      CV_32FC1 depth (m along the view direction, +infinity where nothing was drawn),
//      and the projection used, so points (joints, nodes) can be drawn onto the render.
// The view is fitted to the image with a margin: the mesh's (or options.fit_box's)
//      projected bounding rectangle, centred, uniform scale. A pixel is covered when its
//      centre lies inside a triangle (edges included); the nearest surface wins, ties go
//      to the earlier triangle. Lighting is two-sided (a face seen from behind is lit as
//      its front), from the camera's upper left, plus an ambient term.
// Deterministic; horizontal image bands are rasterised in parallel (tbb::parallel_for).
// Errors (std::invalid_argument, a caller bug): colours or normals not parallel to the
//      positions, a triangle index out of range, a zero or parallel view/up, an image
//      smaller than 8x8 or a margin that leaves no room.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <opencv2/core.hpp>
#include <vector>

namespace skelseg {

struct RenderView {
  Eigen::Vector3d direction = -Eigen::Vector3d::UnitZ();  // the camera looks along this
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();          // screen up (made orthogonal)
};

// The model frame's standard views (+Y up; a toy faces +Z, its left is +X).
RenderView front_view();  // from +Z looking along -Z: the toy's left on the image's right
RenderView side_view();   // from +X (the toy's left side) looking along -X
RenderView top_view();    // from above looking down; the toy's front towards the image's bottom
// The view turned by yaw (radians) about +Y: for a toy whose front is (sin yaw, 0, cos
// yaw) rather than +Z (skeleton/toy_facing_yaw.h).
RenderView turned(const RenderView& view, double yaw);

struct RenderOptions {
  int width = 480;   // pixels
  int height = 480;  // pixels
  int margin = 16;   // pixels kept free on every side
  std::array<uint8_t, 3> background = {255, 255, 255};  // RGB
  double ambient = 0.3;  // shade = ambient + (1 - ambient) * max(0, n . light)
  // When set, this model-frame box (not the mesh) is fitted to the image: renders of
  // several poses then share one scale and placement.
  std::optional<Eigen::AlignedBox3d> fit_box;
  // Skip triangles facing away from the camera (CCW = front, as the mesh's outward
  // normals). For closed, outward-oriented surfaces only, where a back face is always
  // behind a front face: the picture is the same, at about half the work.
  bool cull_back_faces = false;
};

// Model frame -> image: pixel x = scale * (p . right) + offset_x, pixel y = offset_y -
// scale * (p . up) (pixel centres at integers + 0.5), depth = p . direction.
struct ScreenProjection {
  Eigen::Vector3d right, up, direction;  // orthonormal, model frame
  double scale = 1;                      // pixels per metre
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  Eigen::Vector2d to_pixel(const Eigen::Vector3d& p) const {
    return Eigen::Vector2d(scale * p.dot(right) + offset.x(), offset.y() - scale * p.dot(up));
  }
  double depth(const Eigen::Vector3d& p) const { return p.dot(direction); }
};

struct MeshRender {
  cv::Mat image;  // CV_8UC3, BGR
  cv::Mat depth;  // CV_32FC1, m
  ScreenProjection projection;
};

MeshRender render_mesh(const std::vector<Eigen::Vector3f>& positions,
                       const std::vector<std::array<int32_t, 3>>& triangles,
                       const std::vector<std::array<uint8_t, 3>>& colors,
                       const std::vector<Eigen::Vector3f>& normals, const RenderView& view,
                       const RenderOptions& options = {});

}  // namespace skelseg
