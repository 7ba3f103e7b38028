#include "fuzz_images.h"

#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

namespace skelseg::fuzz {

FuzzImages write_fuzz_images(const std::filesystem::path& folder) {
  std::filesystem::create_directories(folder);
  FuzzImages images{folder / "depth.png", folder / "color.png", folder / "depth640.png"};
  cv::Mat depth(3, 4, CV_16UC1, cv::Scalar(500)), color(3, 4, CV_8UC3, cv::Scalar(10, 200, 30));
  cv::Mat big(480, 640, CV_16UC1, cv::Scalar(800));
  if (!cv::imwrite(images.depth_4x3.string(), depth) || !cv::imwrite(images.color_4x3.string(), color) ||
      !cv::imwrite(images.depth_640x480.string(), big)) {
    throw std::runtime_error("cannot write the fuzz images into " + folder.string());
  }
  return images;
}

}  // namespace skelseg::fuzz
