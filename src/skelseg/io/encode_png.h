// PNG bytes of an image: report figures (base64 by the caller) and scan frames.
//
// In : a CV_8UC1 (gray), CV_8UC3 (B,G,R), CV_8UC4 (B,G,R,A) or CV_16UC1 (16-bit gray, e.g.
//      depth in millimetres) image, not empty; PngEncodeOptions.
// Out: the PNG file's bytes; decode_png (and cv::imdecode) give the same pixels back.
// Errors: an empty or other-typed image, or a level outside -1..9, is an InternalError (a
//      caller bug); so is an encoder failure (out of memory).
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace skelseg {

struct PngEncodeOptions {
  // zlib level 0..9; -1 = OpenCV's default for imencode without parameters: level 1
  // (Z_BEST_SPEED) with the SUB row filter and the RLE strategy, the fastest setting that
  // still compresses a rendered figure well. A level 0..9 uses libpng's adaptive filters and
  // zlib's default strategy, as OpenCV's IMWRITE_PNG_COMPRESSION does.
  int compression_level = -1;
};

std::string encode_png(const cv::Mat& image, const PngEncodeOptions& options = {});

}  // namespace skelseg
