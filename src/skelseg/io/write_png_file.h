// Writes an image as a PNG file (encode_png.h): the drop-in for cv::imwrite(path, image,
// {IMWRITE_PNG_COMPRESSION, level}).
//
// In : the target path, the image (types as encode_png), PngEncodeOptions.
// Out: the file, written in place (not atomically: callers write into a staging folder).
// Errors: InternalError for an image encode_png refuses, or "cannot write PATH: reason".
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>

#include "skelseg/io/encode_png.h"

namespace skelseg {

void write_png_file(const std::filesystem::path& path, const cv::Mat& image, const PngEncodeOptions& options = {});

}  // namespace skelseg
