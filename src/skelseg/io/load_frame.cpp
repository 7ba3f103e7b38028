#include "skelseg/io/load_frame.h"

#include <opencv2/imgproc.hpp>

#include "skelseg/core/error.h"
#include "skelseg/io/decode_image.h"
#include "skelseg/io/image_size_from_header.h"
#include "skelseg/io/read_image_file.h"

namespace skelseg {

namespace {

const ScanFrame& frame_of(const Scan& scan, size_t frame) {
  if (frame >= scan.frames.size()) {
    throw InternalError("frame " + std::to_string(frame) + " requested from a scan with " +
                        std::to_string(scan.frames.size()) + " frames");
  }
  return scan.frames[frame];
}

std::string depth_name(int depth) {
  switch (depth) {
    case CV_8U: return "8-bit";
    case CV_8S: return "signed 8-bit";
    case CV_16U: return "16-bit";
    case CV_16S: return "signed 16-bit";
    case CV_32S: return "32-bit integer";
    case CV_32F: return "32-bit float";
    case CV_64F: return "64-bit float";
    default: return "unusual-depth";
  }
}

std::string describe(const cv::Mat& m) {
  return depth_name(m.depth()) + " " + std::to_string(m.channels()) + "-channel";
}

std::string size_text(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// Reads the file, checks its header's size against the intrinsics, and only then decodes
// it: a header may claim any size, and decoding allocates it (image_size_from_header.h).
cv::Mat read_image(const std::filesystem::path& path, const std::string& field, const Intrinsics& k,
                   const char* intrinsics_name) {
  const std::string bytes = read_image_bytes(path, field);
  const cv::Size header = image_size_from_header(bytes, path.string(), field);
  if (header.width != k.width || header.height != k.height) {
    throw InputError(path.string(), field,
                     "expected " + size_text(k.width, k.height) + " pixels (" + intrinsics_name +
                         "), got " + size_text(header.width, header.height));
  }
  return decode_image(bytes, path.string(), field);
}

void check_size(const cv::Mat& m, const Intrinsics& k, const std::filesystem::path& path,
                const std::string& field, const char* intrinsics_name) {
  if (m.cols != k.width || m.rows != k.height) {
    throw InputError(path.string(), field,
                     "expected " + size_text(k.width, k.height) + " pixels (" + intrinsics_name +
                         "), got " + size_text(m.cols, m.rows));
  }
}

}  // namespace

cv::Mat load_depth(const Scan& scan, size_t frame) {
  const ScanFrame& f = frame_of(scan, frame);
  const std::string field = "frame " + std::to_string(frame);
  cv::Mat m = read_image(f.depth, field, scan.depth_intrinsics, "depth_intrinsics");
  if (m.type() != CV_16UC1) {
    throw InputError(f.depth.string(), field,
                     "expected a 16-bit single-channel PNG, got " + describe(m));
  }
  check_size(m, scan.depth_intrinsics, f.depth, field, "depth_intrinsics");
  return m;
}

cv::Mat load_color(const Scan& scan, size_t frame) {
  const ScanFrame& f = frame_of(scan, frame);
  if (f.color.empty()) return cv::Mat();
  const std::string field = "frame " + std::to_string(frame);
  cv::Mat m = read_image(f.color, field, scan.color_intrinsics, "color_intrinsics");
  if (m.depth() != CV_8U || (m.channels() != 1 && m.channels() != 3 && m.channels() != 4)) {
    throw InputError(f.color.string(), field,
                     "expected an 8-bit gray, RGB or RGBA image, got " + describe(m));
  }
  check_size(m, scan.color_intrinsics, f.color, field, "color_intrinsics");
  cv::Mat rgb;
  if (m.channels() == 1) cv::cvtColor(m, rgb, cv::COLOR_GRAY2RGB);
  else if (m.channels() == 3) cv::cvtColor(m, rgb, cv::COLOR_BGR2RGB);
  else cv::cvtColor(m, rgb, cv::COLOR_BGRA2RGB);
  return rgb;
}

}  // namespace skelseg
