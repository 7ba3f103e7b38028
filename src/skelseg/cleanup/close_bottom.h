// Closes the solid's bottom where the ground was cut away (paper 5.1: "we check the
// right above layers on the rejected volume ... if it is internal, then we attach
// the exterior under this voxel"), so the cleaned zero level set is watertight.
//
// In : the grid and its model-frame heights (model_aligned_grid.h), the ground
//      removal (remove_ground.h: layers j < ground_layers are ground, cut height h),
//      the solid labels (classify_visibility.h), the truncation (m), epsilon (m, > 0:
//      the smallest |sdf| kept so no voxel sits exactly on the surface); sdf, the
//      cleaned signed field (m, negative inside) built from the labels, edited in place.
// Out: sdf with
//        ground voxels (y <= h):  clamp(h - y, epsilon, truncation)   (exterior)
//        solid voxels (y > h):    min(max(sdf, h - y), -epsilon)      (still solid)
//        exterior voxels (y > h): unchanged
//      i.e. the solid intersected with the half-space y > h (a CSG max). Ground
//      removal already made every voxel beneath the lowest solid layer exterior in the
//      labels; this makes the signed field agree (the raw TSDF under the toy is
//      negative: the fused floor merges with the toy's underside) and places the
//      cap's zero crossing at y = h exactly (linear interpolation between a solid
//      voxel at y > h and the ground voxel below it). The cap thus sits h =
//      margin above the ground plane. When the grid has no ground layer (its
//      bottom is above h), the lowest layer's solid voxels lie on the grid's face:
//      the cap forms against the outside of the grid, which a mesher treats as
//      exterior.
//      Returns the number of cap voxels: solid voxels of the layer right above the
//      ground (j = ground_layers), each of which has an exterior voxel beneath it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "skelseg/cleanup/model_aligned_grid.h"
#include "skelseg/cleanup/remove_ground.h"
#include "skelseg/core/volume.h"

namespace skelseg {

size_t close_bottom(const VolumeGrid& grid, const ModelAlignedGrid& aligned,
                    const GroundRemoval& ground, const std::vector<uint8_t>& solid,
                    float truncation, float epsilon, std::vector<float>& sdf);

}  // namespace skelseg
