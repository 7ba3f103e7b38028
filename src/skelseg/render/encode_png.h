// PNG bytes of an image, for embedding in report.html (base64 by the caller).
//
// In : a CV_8UC1, CV_8UC3 (BGR) or CV_8UC4 (BGRA) image, not empty.
// Out: the PNG file's bytes. Errors: an empty or other-typed image is
//   std::invalid_argument (a caller bug); an encoder failure is an InternalError.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace skelseg {

std::string encode_png(const cv::Mat& image);

}  // namespace skelseg
