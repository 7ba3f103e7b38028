// Decodes a PNG or JPEG file's bytes, the only image formats FORMATS.md allows, chosen by
// their signature (decode_png.h, decode_jpeg.h): the drop-in for
// cv::imdecode(bytes, IMREAD_UNCHANGED) without linking OpenCV's imgcodecs (whose GDAL,
// GDCM, OpenEXR, ... dependencies cost every skelseg process ~0.2 s of start-up).
//
// In : the file's bytes; the file's name and the field/frame, for errors only.
// Out: the image as decode_png / decode_jpeg give it (B,G,R(,A) order; 16 bits kept).
// Errors: InputError(file, field, ...) for any other format or bad data.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace skelseg {

cv::Mat decode_image(const std::string& bytes, const std::string& file, const std::string& field);

}  // namespace skelseg
