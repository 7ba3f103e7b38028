// Chooses the fusion volume: an axis-aligned cube in world coordinates.
//
// Rules, in order of precedence (the caller picks the overload):
//  (a) a scan's VolumeHint: origin = the cube's minimum corner (world, m), edge `size` (m),
//      `resolution` voxels per edge.
//  (b) configuration values {size_m, resolution, origin}: used as (a) when origin is given.
//  (c) no origin known: auto-centre. The cube (size_m, resolution) is centred at the
//      least-squares point closest to all cameras' optical axes,
//        c = argmin_p sum_f |(I - a_f a_f^T)(p - o_f)|^2
//      (o_f the camera centre, a_f its unit viewing direction, the camera's +z in world):
//      cameras on a ring around a toy all look at it, so their axes meet near it.
// Out: a VolumeGrid with grid_to_world a pure translation to the minimum corner,
//      voxel_size = size / resolution, dims = resolution^3.
// Errors (InputError, field named): non-positive or non-finite size, resolution outside
//      [1, 2048]; for (c): no cameras, optical axes (nearly) parallel so that the point is
//      undefined, or the point lies behind more than half of the cameras.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "skelseg/core/scan.h"
#include "skelseg/core/volume.h"

namespace skelseg {

struct VolumeConfig {
  double size_m = 0.25;                   // cube edge (m); the paper's 0.25 m cube
  int resolution = 128;                   // voxels per edge; the paper's 128^3
  std::optional<Eigen::Vector3d> origin;  // minimum corner (world, m); empty = auto-centre
};

// (a) The scan's hint. `source` names where it came from, for errors ("scan.json").
VolumeGrid choose_volume_grid(const VolumeHint& hint, const std::string& source = "");

// (b) or (c): config values, auto-centred on the cameras when config.origin is empty.
VolumeGrid choose_volume_grid(const VolumeConfig& config,
                              const std::vector<Eigen::Isometry3d>& camera_to_world,
                              const std::string& source = "");

// The least-squares point closest to all cameras' optical axes (rule (c) above).
Eigen::Vector3d closest_point_to_optical_axes(const std::vector<Eigen::Isometry3d>& camera_to_world,
                                              const std::string& source = "");

}  // namespace skelseg
