// Separates exterior from interior voxels by visibility from five directions
// (paper 5.1, after Dionne & de Lasa): the four horizontal ones and top-down, not
// bottom-up (the ground hides the underside).
//
// In : the volume, in a grid aligned with the model frame (grid y = up; see
//      model_aligned_grid.h), so the directions are the grid axes +x, -x, +z, -z
//      (horizontal) and -y (rays entering through the top face, travelling down);
//      ground_layers from remove_ground.h (layers j < ground_layers are ground); options.
// Out: solid, one byte per voxel (grid order, x-fastest): 1 = interior (solid),
//      0 = exterior.
// Rule: a voxel is OCCUPIED when observed inside a surface: weight > 0 and tsdf < 0,
//   and not ground. A voxel is EXTERIOR when a ray along one of the five directions,
//   entering from outside the grid, reaches it without meeting an occupied voxel
//   (the occupied voxel that stops a ray is not reached: it is part of the solid),
//   or when it is ground (ground is transparent: rays pass through it, and it is
//   never occupied). Every other voxel is interior: the toy's shell, its
//   never-observed inside, and the free sides of spurious inner surfaces (paper
//   Fig. 2b) that no ray reaches, so the solid is filled.
// Cost: one pass computing occupancy, then one linear sweep per axis (O(voxels)
//   each), TBB-parallel over rows (x) or slices (z: per layer j; y: per slice k);
//   every voxel is written by one task, so the result is the same for any thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "skelseg/core/volume.h"

namespace skelseg {

struct ClassifyVisibilityOptions {
  // TBB grain size in rows/slices; 0 = let TBB choose. Never changes the result.
  int grain = 0;
};

std::vector<uint8_t> classify_visibility(const TsdfVolume& volume, int ground_layers,
                                         const ClassifyVisibilityOptions& options = {});

}  // namespace skelseg
