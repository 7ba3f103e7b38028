// A camera calibration file for capture ("skelseg-calibration/1"), overriding what
// the device reports.
//
// In : a JSON file:
//   {"format": "skelseg-calibration/1",
//    "color_intrinsics": {"width": 640, "height": 480, "fx": ..., "fy": ..., "cx": ..., "cy": ...,
//                         "distortion": [k1, k2, p1, p2, k3]},      // distortion optional
//    "depth_intrinsics": {...},       // optional, with depth_to_color: the depth camera's own
//    "depth_to_color": [16 numbers]}  // optional: rigid, depth camera frame -> colour camera frame
// Out: Calibration. Without depth_intrinsics the device is asked to register depth to
//      colour, and the recorded depth has the colour camera's intrinsics (FORMATS.md:
//      registered); with them (both keys or neither), depth is recorded unregistered
//      and scan.json carries both intrinsics and depth_to_color.
// Any bad or unknown field is an InputError naming the file and the JSON pointer.
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <optional>

#include "skelseg/core/camera.h"

namespace skelseg {

struct Calibration {
  Intrinsics color;                        // the colour camera (and registered depth)
  std::optional<Intrinsics> depth;         // unregistered depth camera, when given
  Eigen::Isometry3d depth_to_color = Eigen::Isometry3d::Identity();
};

Calibration read_calibration(const std::filesystem::path& file);

}  // namespace skelseg
