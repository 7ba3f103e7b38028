// The pixel size of a PNG or JPEG image, read from its header without decoding it.
//
// In : the file's bytes (at least its header), the file's name and the field/frame for
//      errors.
// Out: width x height in pixels. Anything but a PNG (IHDR) or a baseline/progressive JPEG
//      (SOFn) header, a truncated header or a zero size is an InputError naming the file.
// Why: FORMATS.md allows only PNG (depth) and PNG or JPEG (colour), and OpenCV would
//      otherwise decode any format it knows by its magic bytes (TIFF, EXR, ...) and
//      allocate whatever size a header claims (a 200-byte JPEG can claim 30000x30000
//      pixels, 2.7 GB) before noticing the data is missing. Callers compare this size
//      with the intrinsics first and decode only a file of the expected size.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace skelseg {

cv::Size image_size_from_header(const std::string& bytes, const std::string& file, const std::string& field);

}  // namespace skelseg
