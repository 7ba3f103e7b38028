#include "skelseg/io/write_png_file.h"

#include <cerrno>
#include <cstring>
#include <fstream>

#include "skelseg/core/error.h"

namespace skelseg {

void write_png_file(const std::filesystem::path& path, const cv::Mat& image, const PngEncodeOptions& options) {
  const std::string bytes = encode_png(image, options);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw InternalError("cannot write " + path.string() + ": " + std::strerror(errno));
}

}  // namespace skelseg
