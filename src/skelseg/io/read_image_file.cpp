#include "skelseg/io/read_image_file.h"

#include <fstream>

#include "skelseg/core/error.h"
#include "skelseg/io/decode_image.h"

namespace skelseg {

std::string read_image_bytes(const std::filesystem::path& path, const std::string& field) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(path.string(), field, "the image file does not exist");
  }
  const auto size = std::filesystem::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (ec || !in) throw InputError(path.string(), field, "the image file cannot be read");
  std::string bytes(size_t(size), '\0');
  in.read(bytes.data(), std::streamsize(bytes.size()));
  // A file that shrank meanwhile reads short: keep what was read (the decoder judges it).
  bytes.resize(size_t(in.gcount()));
  if (in.bad()) throw InputError(path.string(), field, "the image file cannot be read");
  return bytes;
}

cv::Mat read_image_file(const std::filesystem::path& path, const std::string& field) {
  return decode_image(read_image_bytes(path, field), path.string(), field);
}

}  // namespace skelseg
