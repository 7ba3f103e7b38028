// Removes the ground plane from a TSDF volume (paper 5.1: "we then remove all the
// voxels under" the ground plane), in a grid aligned with the model frame.
//
// In : the volume (its grid must be aligned: grid y = the model's up, see
//      model_aligned_grid.h), world_to_model (the ground plane is y_model = 0), options.
// Out: GroundRemoval: every voxel whose centre is at or below the cut height
//      h = margin_voxels * voxel_size (model y, m; "at" within 1e-9 voxel) is ground; as the grid is aligned
//      these are whole layers, j < ground_layers. Ground voxels are exterior and
//      transparent for the visibility rays (classify_visibility.h). Nothing is
//      edited: the cleaned signed field is built by clean_volume.h.
// Why a margin: the fused floor is noisy by a millimetre or so and merges with the
//   toy's underside, so the voxels straddling the plane are cut too. The bottom cap
//   (close_bottom.h) then sits at y = h.
// Errors: InputError for a misaligned grid, a negative or non-finite margin.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>

#include "skelseg/core/volume.h"

namespace skelseg {

struct RemoveGroundOptions {
  // Voxels this many voxel sizes above the plane are still ground (>= 0). One voxel
  // covers the fused floor's noise (about 1 mm at half a metre) at 2 mm voxels.
  double margin_voxels = 1.0;
};

struct GroundRemoval {
  double cut_height = 0;      // h, model y (m): voxels with centre y <= h are ground
  int ground_layers = 0;      // layers j < ground_layers are ground (0..dims.y)
  size_t removed = 0;         // voxels removed as ground (all voxels of those layers)
  size_t removed_occupied = 0;  // of those, observed inside a surface (weight > 0, tsdf < 0)
};

GroundRemoval remove_ground(const TsdfVolume& volume, const Eigen::Isometry3d& world_to_model,
                            const RemoveGroundOptions& options = {});

}  // namespace skelseg
