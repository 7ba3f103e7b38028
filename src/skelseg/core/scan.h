// An RGB-D scan: intrinsics, frames (depth and optional colour image paths with
// their camera-to-world poses) and an optional volume hint. Paths are absolute
// once read. See FORMATS.md section 1.
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "skelseg/core/camera.h"

namespace skelseg {

struct ScanFrame {
  std::filesystem::path depth;   // absolute path of the 16-bit depth PNG
  std::filesystem::path color;   // absolute path of the colour image; empty when absent
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();  // depth camera
  double time = 0.0;             // seconds; 0 when the source gives none
  std::string source;            // where it was declared, for errors ("scan.json:/frames/3")
};

// The fusion volume given by the scan: an axis-aligned cube in world coordinates.
struct VolumeHint {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // minimum corner, world (m)
  double size = 0.25;                                // edge length (m)
  int resolution = 128;                              // voxels per edge
};

struct Scan {
  std::string format;  // "skelseg-scan/1", "tum-rgbd", "7scenes"
  std::string name;
  std::filesystem::path root;         // the folder holding the scan
  std::filesystem::path description;  // scan.json, or the folder for other layouts
  double depth_scale = 1000.0;        // stored value / depth_scale = metres
  Intrinsics depth_intrinsics;
  Intrinsics color_intrinsics;        // equals depth_intrinsics when not given
  Eigen::Isometry3d depth_to_color = Eigen::Isometry3d::Identity();
  std::vector<ScanFrame> frames;
  std::optional<VolumeHint> volume;

  // The colour camera's pose for a frame: camera_to_world * inverse(depth_to_color).
  Eigen::Isometry3d color_camera_to_world(size_t frame) const {
    return frames.at(frame).camera_to_world * depth_to_color.inverse();
  }
};

}  // namespace skelseg
