// A perspective software rasteriser: what a scan's camera would see of a mesh. The
// texture stage uses it for visibility (which triangle owns each pixel, at what depth)
// and its measurement renders the baked texture, or the vertex colours, from each
// frame's pose to compare with the photo.
//
// In : positions (any frame, m), CCW triangles, the camera (Intrinsics: pixel (0,0) is the
//      centre of the top-left pixel; distortion applied to the vertices only, the triangle
//      between them is straight), the mesh frame -> camera transform, and optionally
//      per-vertex RGB colours or a texture (per-corner UVs in glTF's convention, (0,0) the
//      image's top-left corner, and an RGB CV_8UC3 image, sampled bilinearly, clamped).
// Out: CameraView: depth (CV_32FC1, z in the camera frame, m; +infinity where nothing was
//      drawn), triangle (CV_32SC1, the triangle drawn at each pixel, -1 none) and, when
//      colours or a texture were given, image (CV_8UC3, RGB). Texture wins over colours.
// A pixel is covered when its centre lies inside the projected triangle (edges
// included); the nearest wins (depth interpolated perspective-correctly), ties go to the
// earlier triangle. Triangles with a vertex behind near_m are skipped; back faces are
// drawn too (the z-buffer decides). Deterministic; single-threaded (callers render
// several frames at once).
// Errors: std::invalid_argument for arrays not parallel or an index out of range (a
//      caller bug).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "skelseg/core/camera.h"

namespace skelseg {

struct CameraView {
  cv::Mat depth;     // CV_32FC1, m
  cv::Mat triangle;  // CV_32SC1
  cv::Mat image;     // CV_8UC3 RGB, or empty
};

struct CameraViewTexture {
  const std::vector<std::array<Eigen::Vector2f, 3>>* corner_uv = nullptr;  // per triangle
  cv::Mat image;                                                           // CV_8UC3 RGB
};

CameraView render_camera_view(const std::vector<Eigen::Vector3f>& positions,
                              const std::vector<std::array<int32_t, 3>>& triangles,
                              const Intrinsics& camera, const Eigen::Isometry3d& mesh_to_camera,
                              const std::vector<std::array<uint8_t, 3>>& colors = {},
                              const CameraViewTexture& texture = {}, double near_m = 0.01);

// Bilinear RGB sample of a CV_8UC3 image at continuous pixel coordinates (pixel (0,0)'s
// centre at (0,0)), clamped to the border.
Eigen::Vector3f sample_bilinear(const cv::Mat& rgb, double x, double y);

}  // namespace skelseg
