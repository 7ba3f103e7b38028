#include "skelseg/io/read_image_file.h"

#include <fstream>
#include <iterator>

#include "skelseg/core/error.h"
#include "skelseg/io/decode_image.h"

namespace skelseg {

cv::Mat read_image_file(const std::filesystem::path& path, const std::string& field) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(path.string(), field, "the image file does not exist");
  }
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) throw InputError(path.string(), field, "the image file cannot be read");
  return decode_image(bytes, path.string(), field);
}

}  // namespace skelseg
