#include "skelseg/io/decode_image.h"

#include "skelseg/core/error.h"
#include "skelseg/io/decode_jpeg.h"
#include "skelseg/io/decode_png.h"

namespace skelseg {

cv::Mat decode_image(const std::string& bytes, const std::string& file, const std::string& field) {
  static const std::string kPngSignature("\x89PNG\r\n\x1a\n", 8);
  if (bytes.compare(0, kPngSignature.size(), kPngSignature) == 0) return decode_png(bytes, file, field);
  if (bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0xFF && static_cast<unsigned char>(bytes[1]) == 0xD8) {
    return decode_jpeg(bytes, file, field);
  }
  throw InputError(file, field, "neither a PNG nor a JPEG file (FORMATS.md allows only these)");
}

}  // namespace skelseg
