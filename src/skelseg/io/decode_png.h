// Decodes PNG bytes into a cv::Mat laid out as cv::imdecode(..., IMREAD_UNCHANGED) lays it
// out (OpenCV 4.6), so the code that used OpenCV's imgcodecs sees the same pixels.
//
// In : the PNG file's bytes; the file's name and the field/frame, for errors only.
// Out: 8-bit files: gray (and gray with a tRNS chunk) -> CV_8UC1; RGB and palette -> CV_8UC3
//      in B,G,R order; anything with alpha (an alpha channel, or a tRNS chunk on RGB or a
//      palette) -> CV_8UC4 B,G,R,A (gray + alpha is gray copied into B, G and R). 1, 2 and
//      4-bit gray is expanded to 8 bits. 16-bit files keep 16 bits (CV_16UC1/3/4, same
//      channel rules), in host byte order: a 16-bit depth PNG is depth in its file's units.
//      No gamma or colour-profile conversion is applied.
// Errors: bytes that are not a whole, valid PNG (bad signature, truncated data, a corrupt
//      critical chunk, a size over 2^15 a side) are an InputError(file, field, ...) naming
//      libpng's reason. Never a crash or an exit(): libpng's errors come back through
//      setjmp/longjmp in a frame that owns no C++ object.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace skelseg {

cv::Mat decode_png(const std::string& bytes, const std::string& file, const std::string& field);

}  // namespace skelseg
