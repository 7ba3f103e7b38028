// The pixel size an image file claims in its header, read without decoding it.
//
// In : a file path. PNG (the IHDR chunk) and JPEG (the first start-of-frame marker) are
//      read; other formats and files too short or malformed to say give nullopt, and
//      are left to the decoder.
// Out: {width, height} in pixels.
// Why: a frame is checked against its intrinsics before it is decoded, so a file that
// claims 40000x40000 pixels is refused from 24 bytes, not after a 3 GB allocation.
#pragma once

#include <filesystem>
#include <optional>

namespace skelseg {

struct ImageSize {
  int width = 0, height = 0;
};

std::optional<ImageSize> read_image_size(const std::filesystem::path& path);

}  // namespace skelseg
