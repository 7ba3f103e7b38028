#include "skelseg/io/image_size_from_header.h"

#include <cstdint>

#include "skelseg/core/error.h"

namespace skelseg {

namespace {

uint32_t big_endian(const std::string& b, size_t at, int bytes) {
  uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | static_cast<uint8_t>(b[at + i]);
  return v;
}

}  // namespace

cv::Size image_size_from_header(const std::string& bytes, const std::string& file, const std::string& field) {
  auto bad = [&](const std::string& why) { return InputError(file, field, why); };
  static const std::string png_magic = "\x89PNG\r\n\x1a\n";
  int64_t width = 0, height = 0;
  if (bytes.compare(0, png_magic.size(), png_magic) == 0) {
    // The first chunk must be IHDR: length 13, "IHDR", width, height (big-endian).
    if (bytes.size() < 24 || bytes.compare(12, 4, "IHDR") != 0) throw bad("PNG without an IHDR header");
    width = big_endian(bytes, 16, 4);
    height = big_endian(bytes, 20, 4);
  } else if (bytes.size() >= 3 && static_cast<uint8_t>(bytes[0]) == 0xFF && static_cast<uint8_t>(bytes[1]) == 0xD8) {
    size_t at = 2;
    for (;;) {
      while (at < bytes.size() && static_cast<uint8_t>(bytes[at]) != 0xFF) ++at;  // to a marker
      while (at < bytes.size() && static_cast<uint8_t>(bytes[at]) == 0xFF) ++at;  // fill bytes
      if (at >= bytes.size()) throw bad("JPEG without a frame header (SOF)");
      const uint8_t marker = static_cast<uint8_t>(bytes[at++]);
      if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;  // no length
      if (marker == 0xD9 || marker == 0xDA) throw bad("JPEG without a frame header (SOF)");
      if (at + 2 > bytes.size()) throw bad("truncated JPEG header");
      const uint32_t length = big_endian(bytes, at, 2);
      if (length < 2) throw bad("corrupt JPEG header");
      const bool frame = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
      if (frame) {
        if (length < 8 || at + 7 > bytes.size()) throw bad("truncated JPEG frame header");
        height = big_endian(bytes, at + 3, 2);
        width = big_endian(bytes, at + 5, 2);
        break;
      }
      at += length;
    }
  } else {
    throw bad("cannot be decoded as an image: not a PNG or JPEG file");
  }
  if (width <= 0 || height <= 0 || width > (1 << 30) || height > (1 << 30)) {
    throw bad("image header gives a size of " + std::to_string(width) + "x" + std::to_string(height) + " pixels");
  }
  return cv::Size(static_cast<int>(width), static_cast<int>(height));
}

}  // namespace skelseg
