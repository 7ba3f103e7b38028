// Camera poses on rings around a toy, as a turntable or hand-held orbit gives.
//
// In : how many cameras and rings, the point to look at (model frame, m), a key.
// Out: camera_to_model poses (OpenCV camera: x right, y down, z forward), ring by
//      ring, in azimuth order. Rings sit at elevations 15/30/45 degrees (3 rings)
//      or 20/40 (2 rings) above the ground, +-2 degrees; each camera 0.42-0.55 m
//      from the target, azimuth jittered +-2 degrees, aim jittered +-4 mm, and no
//      roll about the view axis (image "up" is the model's +Y).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace skelseg {

struct RingCamera {
  Eigen::Isometry3d camera_to_model = Eigen::Isometry3d::Identity();
  int ring = 0;
  double azimuth = 0;    // rad, from the toy's front (+Z) towards its left (+X)
  double elevation = 0;  // rad above the ground
};

std::vector<RingCamera> ring_cameras(int cameras, int rings, const Eigen::Vector3d& target,
                                     uint64_t key);

}  // namespace skelseg
