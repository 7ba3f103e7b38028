// Labelled points on the visible (outer) surface of a toy.
//
// In : the model (model frame), about how many candidate points to draw, a key.
// Out: points on the boundary of the union of primitives, uniform by area,
//      each with its primitive's bone label (index into tree.bones()). Points
//      inside another primitive (hidden parts, contact overlaps) or inside the
//      ground slab are left out, so the count is somewhat below `candidates`.
//      A rigged character (ToyModel::rigged): points uniform by area on its triangles,
//      labelled with the bone of their artist weights (RiggedToy::bone_at), kept where at
//      least one of 26 directions (axes, face and corner diagonals) sees them from outside:
//      a part hidden inside another part (artists' meshes interpenetrate) gives none.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "skelseg/synth/toy_model.h"

namespace skelseg {

struct SurfaceSamples {
  std::vector<Eigen::Vector3d> points;  // model frame (m)
  std::vector<int> labels;              // bone index per point
};

SurfaceSamples sample_surface(const ToyModel& model, int candidates, uint64_t key);

}  // namespace skelseg
