#include "skelseg/synth/board_on_slab.h"

namespace skelseg {

Eigen::Isometry3d board_on_slab(const MarkerBoard& board) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = Eigen::Vector3d::UnitX();
  t.linear().col(1) = Eigen::Vector3d::UnitZ();
  t.linear().col(2) = -Eigen::Vector3d::UnitY();
  t.translation() = Eigen::Vector3d(-0.5 * board.width(), 0.0, -0.5 * board.height());
  return t;
}

}  // namespace skelseg
