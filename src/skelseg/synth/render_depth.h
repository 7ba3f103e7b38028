// Ray casts one registered RGB-D view of a toy model (no noise; see depth_noise.h).
//
// In : the model (model frame), pinhole intrinsics (no distortion), the camera's
//      pose camera_to_model (OpenCV camera: x right, y down, z forward).
// Out: per pixel (row-major): the true depth z in the camera frame (m; 0 where the
//      ray misses everything), what was hit, |cos| of the incidence angle, and a
//      Lambert-shaded colour (8-bit RGB in memory order R,G,B) with a tint and a
//      stripe pattern per bone and a checker on the slab's top face.
// Each ray is intersected in closed form with every primitive whose bounding
// sphere it meets, and with the slab box; the nearest hit wins.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "skelseg/core/camera.h"
#include "skelseg/synth/toy_model.h"

namespace skelseg {

// Values of RenderedView::hit besides primitive indices (>= 0; for a rigged character,
// triangle indices).
constexpr int kHitNothing = -1;
constexpr int kHitSlabTop = -2;   // the slab's top face: the ground plane
constexpr int kHitSlabSide = -3;  // the slab's sides or bottom

struct RenderedView {
  int width = 0, height = 0;
  std::vector<double> depth;          // m, camera z; 0 = no hit
  std::vector<int> hit;               // primitive index, or a kHit* value
  std::vector<float> cos_incidence;   // |ray . normal| in [0,1]; 0 where no hit
  cv::Mat color;                      // CV_8UC3, channels R,G,B
};

RenderedView render_depth(const ToyModel& model, const Intrinsics& intrinsics,
                          const Eigen::Isometry3d& camera_to_model);

// The flat colour (linear 0..1 RGB) of a bone before the pattern and shading.
Eigen::Vector3d bone_albedo(int bone);

}  // namespace skelseg
