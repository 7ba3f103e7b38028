// Where a synthetic scan's marker board lies: flat on the ground slab's top face,
// centred under the toy.
//
// In : the board (its printed width and height, m).
// Out: board_to_model (model frame: +Y up, the slab's top face is y = 0): the board's
//      x axis along model +X, its y axis along model +Z, so its z axis (into the
//      board) is model -Y and the cameras above see its printed face.
#pragma once

#include <Eigen/Geometry>

#include "skelseg/capture/read_marker_board.h"

namespace skelseg {

Eigen::Isometry3d board_on_slab(const MarkerBoard& board);

}  // namespace skelseg
