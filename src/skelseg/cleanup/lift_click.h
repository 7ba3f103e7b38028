// Lifts a colour-image click to a 3D world point through its frame's depth and pose
// (paper 4.2: "clicked points are projected into a 3D domain").
//
// In : the scan (intrinsics, depth_to_color, poses); the click (frame, colour pixel);
//      that frame's decoded depth (CV_16UC1 as stored, value / scan.depth_scale = m,
//      0 = no data; see io/load_frame.h); options.
// Out: the world point (m) on the click's colour-camera ray (undistorted through
//      Intrinsics::unproject) at the depth, along the colour camera's z, of the surface
//      the depth image sees there.
// Method (one path for registered and unregistered cameras): every valid depth pixel
//   is unprojected, moved into the colour camera by depth_to_color and projected
//   with the colour intrinsics. Among those landing in the colour pixel cell of the
//   click (|dx|, |dy| <= 0.5 px) the one nearest the colour camera wins (a z-buffer:
//   the visible surface). When none lands there (a hole, or a depth camera of lower
//   resolution) the one landing nearest the click within options.search_radius_px
//   colour pixels wins (ties: nearest the camera). With registered cameras this is
//   the click's own depth pixel, else its nearest valid neighbour.
// Errors: no depth within search_radius_px -> InputError at the click's source
//   ("no depth within N px of pixel (u, v) in frame F"); a frame outside the scan is
//   an InputError there too. A depth Mat of the wrong type or size is an
//   InternalError (the caller decodes it with load_depth, which checks the file).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "skelseg/core/annotations.h"
#include "skelseg/core/scan.h"

namespace skelseg {

struct LiftOptions {
  double search_radius_px = 4.0;  // colour pixels searched around a click without depth
};

Eigen::Vector3d lift_click(const Scan& scan, const Click& click, const cv::Mat& depth_u16,
                           const LiftOptions& options = {});

}  // namespace skelseg
