// Loads one frame's images of a Scan (see read_scan.h), checked against the scan.
//
// load_depth: the depth image exactly as stored, CV_16UC1 (value / scan.depth_scale = m,
//   0 = no data), of size depth_intrinsics. An 8-bit or multi-channel image, a size
//   mismatch, or a missing/undecodable file is an InputError naming the file and frame.
// load_color: the colour image as CV_8UC3 in RGB order (OpenCV reads BGR; gray and
//   RGBA are converted), of size color_intrinsics; an empty Mat when the frame has
//   no colour. 16-bit colour, size mismatches and bad files are InputErrors.
// A frame index out of range is an InternalError (the caller's bug, not the data's).
#pragma once

#include <cstddef>
#include <opencv2/core.hpp>

#include "skelseg/core/scan.h"

namespace skelseg {

cv::Mat load_depth(const Scan& scan, size_t frame);
cv::Mat load_color(const Scan& scan, size_t frame);

}  // namespace skelseg
