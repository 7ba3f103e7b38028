#include "fuzz_images.h"

#include <stdexcept>

#include "skelseg/io/write_png_file.h"

namespace skelseg::fuzz {

FuzzImages write_fuzz_images(const std::filesystem::path& folder) {
  std::filesystem::create_directories(folder);
  FuzzImages images{folder / "depth.png", folder / "color.png", folder / "depth640.png"};
  cv::Mat depth(3, 4, CV_16UC1, cv::Scalar(500)), color(3, 4, CV_8UC3, cv::Scalar(10, 200, 30));
  cv::Mat big(480, 640, CV_16UC1, cv::Scalar(800));
  write_png_file(images.depth_4x3, depth);
  write_png_file(images.color_4x3, color);
  write_png_file(images.depth_640x480, big);
  return images;
}

}  // namespace skelseg::fuzz
