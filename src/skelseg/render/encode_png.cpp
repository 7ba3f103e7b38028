#include "skelseg/render/encode_png.h"

#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <vector>

#include "skelseg/core/error.h"

namespace skelseg {

std::string encode_png(const cv::Mat& image) {
  if (image.empty() || image.depth() != CV_8U ||
      (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
    throw std::invalid_argument("encode_png: needs a non-empty 8-bit 1, 3 or 4 channel image");
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", image, bytes)) throw InternalError("encode_png: OpenCV failed to encode a PNG");
  return std::string(bytes.begin(), bytes.end());
}

}  // namespace skelseg
