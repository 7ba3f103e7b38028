// Reads and decodes a PNG or JPEG file (decode_image.h): the drop-in for
// cv::imread(path, IMREAD_UNCHANGED). Callers that must bound the allocation a header can
// claim check image_size_from_header first (load_frame.h does); this one does not.
//
// In : the file's path; the field/frame, for errors only.
// Out: the image as decode_image gives it (B,G,R(,A) order; 16 bits kept).
// Errors: InputError(path, field, ...) for a missing or unreadable file, another format or
//      bad data.
// read_image_bytes: the file's bytes only (one read of its size), with the same errors for
//      a missing or unreadable file; load_frame checks the header before decoding them.
#pragma once

#include <opencv2/core.hpp>
#include <filesystem>
#include <string>

namespace skelseg {

std::string read_image_bytes(const std::filesystem::path& path, const std::string& field = "");
cv::Mat read_image_file(const std::filesystem::path& path, const std::string& field = "");

}  // namespace skelseg
