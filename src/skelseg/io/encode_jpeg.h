// JPEG bytes of an 8-bit image (tests, and colour frames where a scan wants JPEG).
//
// In : a CV_8UC3 (B,G,R) or CV_8UC1 (gray) image, not empty; JpegEncodeOptions.
// Out: a baseline JFIF file's bytes, 4:2:0 chroma for colour (as OpenCV 4.6's imencode(".jpg")
//      with its default quality 95); decode_jpeg reads it back (lossy: close, not equal).
// Errors: an empty or other-typed image, or a quality outside 1..100, is an InternalError (a
//      caller bug); so is an encoder failure.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace skelseg {

struct JpegEncodeOptions {
  int quality = 95;  // libjpeg quality 1..100 (OpenCV's IMWRITE_JPEG_QUALITY default)
};

std::string encode_jpeg(const cv::Mat& image, const JpegEncodeOptions& options = {});

}  // namespace skelseg
