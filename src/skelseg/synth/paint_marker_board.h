// Paints a marker board onto the ground slab's top face of a rendered view.
//
// In : the view (render_depth.h), the camera's intrinsics and camera_to_model, the
//      board's texture and board_to_model (board_on_slab.h), the supersampling.
// Out: view.color changed in place at every pixel whose centre sees the slab's top
//      face: the mean board reflectance over supersample^2 rays spread over the pixel
//      (the slab's paper around the board is white, 0.9), times the Lambert shading
//      render_depth gives that face. Depth, hits and incidence are untouched.
// Why supersampling: a sensor integrates light over a pixel; sharp one-ray edges
// would bias corner detection by a fraction of a pixel.
#pragma once

#include <Eigen/Geometry>

#include "skelseg/core/camera.h"
#include "skelseg/synth/board_texture.h"
#include "skelseg/synth/render_depth.h"

namespace skelseg {

void paint_marker_board(RenderedView& view, const Intrinsics& intrinsics,
                        const Eigen::Isometry3d& camera_to_model, const BoardTexture& texture,
                        const Eigen::Isometry3d& board_to_model, int supersample = 4);

}  // namespace skelseg
