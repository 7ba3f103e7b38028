// Reads a recorded RGB-D scan's description (not its images: see load_frame.h).
//
// In : a folder, or a scan.json file. The layout is detected from the folder:
//   - scan.json present          -> "skelseg-scan/1" (FORMATS.md section 1, exactly)
//   - rgb.txt + depth.txt        -> "tum-rgbd" (TUM RGB-D benchmark layout)
//   - frame-XXXXXX.depth.png     -> "7scenes" (Microsoft 7-Scenes / 3DMatch layout)
// Out: a Scan with absolute image paths, camera-to-world poses in metres, intrinsics
//   in pixels, depth_scale (stored value / depth_scale = metres).
// Every problem is an InputError naming the file and the field, line or frame.
//
// Decisions (documented here because FORMATS.md leaves them open):
//   skelseg-scan/1: "name" is optional (the folder name is used); image paths are relative
//     to the folder of scan.json (an absolute path is accepted as is); every other field
//     follows FORMATS.md; unknown fields are errors at every level, top level included,
//     so a misspelt optional field ("volum") can never silently fall back to a default.
//     A frame's "camera_to_world" is required, "time" is optional (0).
//     color_intrinsics defaults to depth_intrinsics.
//   tum-rgbd: groundtruth.txt is required (fusion needs poses); depth_scale 5000.
//     Intrinsics come from intrinsics.K.txt or camera-intrinsics.txt (3x3 K) when the
//     folder has one, else TUM's published default fx = fy = 525, cx = 319.5, cy = 239.5,
//     which is only accepted for 640x480 depth images. width/height are read from the
//     first depth image. rgb.txt is optional. Each depth frame takes the nearest rgb
//     frame (none when no rgb is within tolerance) and the nearest pose (the frame is
//     dropped when no pose is within tolerance; if no frame remains it is an error).
//     time = the depth timestamp. Listed files that are used must exist.
//   7scenes: depth_scale 1000 (mm); intrinsics file (camera-intrinsics.txt or
//     intrinsics.K.txt, a 3x3 K) is required; width/height from the first depth image;
//     colour is assumed registered to depth (color_intrinsics = depth_intrinsics);
//     a frame without frame-N.color.png has no colour; frame-N.pose.txt is required.
#pragma once

#include <filesystem>

#include "skelseg/core/scan.h"

namespace skelseg {

struct ReadScanOptions {
  // TUM RGB-D: the largest |t_depth - t_rgb| and |t_depth - t_pose| (s) for an association.
  double tum_max_time_difference = 0.02;
  // 7-Scenes / TUM: tolerance of the rotation orthonormality check and the quaternion
  // norm check (real pose files carry float noise of about 1e-6).
  double pose_tolerance = 1e-3;
};

Scan read_scan(const std::filesystem::path& path, const ReadScanOptions& options = {});

}  // namespace skelseg
