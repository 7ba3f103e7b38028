// Small valid images the folder-based fuzz targets point their text files at, so that a
// mutated description still reaches the image checks (4x3 and 640x480 depth, 4x3 colour).
#pragma once

#include <filesystem>

namespace skelseg::fuzz {

struct FuzzImages {
  std::filesystem::path depth_4x3;      // 16-bit, 1 channel
  std::filesystem::path color_4x3;      // 8-bit, 3 channels
  std::filesystem::path depth_640x480;  // 16-bit, 1 channel (TUM's default intrinsics)
};
// Written once into `folder` (absolute paths returned; the folder is created).
FuzzImages write_fuzz_images(const std::filesystem::path& folder);

}  // namespace skelseg::fuzz
