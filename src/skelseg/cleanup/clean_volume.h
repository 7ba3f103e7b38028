// The cleaned solid of a fused toy (paper 5.1): ground removed, internal artefacts
// removed by five-direction visibility, bottom closed.
//
// In : the fused TsdfVolume in a grid aligned with the model frame (grid y = up,
//      see model_aligned_grid.h), world_to_model, options.
// Out: CleanVolume over the same grid:
//   solid  1 = interior voxel (classify_visibility.h after remove_ground.h).
//   sdf    signed field (m), NEGATIVE INSIDE (the opposite of the TSDF's convention),
//          clamped to [-truncation, +truncation], |sdf| >= epsilon, and
//          sdf < 0 exactly where solid = 1:
//            solid, observed inside (weight > 0, tsdf < 0): min(tsdf, -eps)  (the shell)
//            solid, otherwise (never observed, or observed free but unreachable):
//                   -truncation (filled)
//            exterior, observed (tsdf >= 0): max(tsdf, +eps)
//            exterior, never observed: +truncation
//          then close_bottom.h (ground layers = distance below the cut, the solid
//          intersected with y > cut), so the zero level set is closed, the bottom
//          cap lying at the cut height (margin above the ground plane).
//   Colour stays in the TsdfVolume (same grid): copying it would double the memory
//   traffic of this stage for no gain.
//   counts (see CleanCounts).
// Errors: InputError for a misaligned grid or bad options (field = the option).
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "skelseg/core/volume.h"

namespace skelseg {

struct CleanVolumeOptions {
  // Voxels up to this many voxel sizes above the ground plane are ground (>= 0): see
  // remove_ground.h. The bottom cap sits at this height.
  double ground_margin_voxels = 1.0;
  // Smallest |sdf| in voxel sizes (0 < value < truncation): keeps every value off
  // zero so solid and sign agree and a mesher never meets a vertex on the surface;
  // small enough (0.05 voxel) not to move any surface visibly.
  double surface_epsilon_voxels = 0.05;
  // TBB grain size in rows/slices, 0 = TBB's choice; never changes the result.
  int grain = 0;

  // Throws InputError (file "cleanup options", field = the option) when out of range.
  void check() const;
};

struct CleanCounts {
  size_t ground_removed = 0;           // voxels at or below the cut (remove_ground.h)
  size_t ground_removed_occupied = 0;  // of those, observed inside a surface (floor, toy's underside)
  // Observed-free voxels (weight > 0, tsdf >= 0) that no ray reaches, now solid: the
  // free sides of spurious inner surfaces. (The other inconsistency, observed-inside
  // voxels ending up exterior, cannot happen above the ground: an occupied voxel
  // stops every ray that would reach it.)
  size_t interior_artifacts_removed = 0;
  size_t filled_unobserved = 0;  // never-observed voxels that are solid (the deep inside)
  size_t filled = 0;             // solid voxels not observed inside: the two above
  size_t solid = 0;              // solid voxels (the paper's "#valid voxels")
  size_t bottom_cap = 0;         // solid voxels of the layer right above the ground
};

struct CleanVolume {
  VolumeGrid grid;
  float truncation = 0;             // m
  double cut_height = 0;            // model y (m) of the cut: ground is at or below it
  int ground_layers = 0;            // layers j < ground_layers are ground
  std::vector<float> sdf;           // grid.count(), m, negative inside
  std::vector<uint8_t> solid;       // grid.count(), 1 = solid
  CleanCounts counts;
};

CleanVolume clean_volume(const TsdfVolume& volume, const Eigen::Isometry3d& world_to_model,
                         const CleanVolumeOptions& options = {});

}  // namespace skelseg
