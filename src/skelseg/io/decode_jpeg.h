// Decodes JPEG bytes into a cv::Mat laid out as cv::imdecode(..., IMREAD_UNCHANGED) lays it
// out (OpenCV 4.6), with the same pixels: OpenCV decodes through the same libjpeg-turbo
// with the default settings (ISLOW integer DCT, fancy upsampling), and so do we.
//
// In : the JPEG file's bytes; the file's name and the field/frame, for errors only.
// Out: a colour (YCbCr or RGB) JPEG -> CV_8UC3 in B,G,R order; a grayscale JPEG -> CV_8UC1.
//      EXIF orientation is ignored, as IMREAD_UNCHANGED ignores it.
// Errors: an InputError(file, field, ...) naming libjpeg's reason for bytes that are not a
//      whole, valid JPEG; stricter than OpenCV, libjpeg's warnings are errors too, so a
//      truncated file ("premature end of data", which libjpeg would fill with gray) or
//      corrupt entropy data is refused, not half decoded. CMYK/YCCK JPEGs are refused
//      (FORMATS.md allows colour JPEG only), as is a size over 2^15 a side. Never a crash or
//      an exit(): libjpeg's error_exit longjmps back to a frame that owns no C++ object.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace skelseg {

cv::Mat decode_jpeg(const std::string& bytes, const std::string& file, const std::string& field);

}  // namespace skelseg
