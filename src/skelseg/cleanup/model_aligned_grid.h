// Checks that a voxel grid is aligned with the model frame and gives the model-frame
// height of its layers (the cleanup stages work in such a grid: see remove_ground.h).
//
// In : the grid (grid_to_world, voxel_size, dims), world_to_model (model frame: +Y
//      up along the ground normal, origin on the ground plane, m), a tolerance.
// Out: ModelAlignedGrid: the model-frame height y of the grid's minimum corner, so
//      that layer j (voxels (*, j, *)) has its centres at y = bottom_y + (j + 0.5) *
//      voxel_size. Grid x and z may be any horizontal axes: the four horizontal
//      visibility directions only need to be horizontal.
// Errors: an InputError (file "tsdf volume", field "grid_to_world") when grid y is
//   not the model's up: |R e_y - e_y| > tolerance with R = rotation of
//   world_to_model * grid_to_world. Fusion must then fuse into an aligned grid
//   (grid_to_world = model_to_world * Translation(min corner in the model frame)).
#pragma once

#include <Eigen/Geometry>

#include "skelseg/core/volume.h"

namespace skelseg {

struct ModelAlignedGrid {
  double bottom_y = 0;    // model y (m) of the grid's minimum corner
  double voxel_size = 0;  // m
  double layer_y(int j) const { return bottom_y + (j + 0.5) * voxel_size; }
};

// 1e-6 (a micro-radian): any transform composed in double passes; a grid built for
// another frame (a tilted world) fails.
constexpr double kGridAlignmentTolerance = 1e-6;

ModelAlignedGrid model_aligned_grid(const VolumeGrid& grid, const Eigen::Isometry3d& world_to_model,
                                    double tolerance = kGridAlignmentTolerance);

}  // namespace skelseg
