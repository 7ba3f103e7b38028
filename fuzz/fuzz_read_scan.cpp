// scan.json (skelseg-scan/1) through read_scan, then each frame's images through load_frame.
// The folder holds depth/000000.png, depth/000001.png (4x3, 16-bit) and color/000000.png
// (4x3 RGB) so a mutated description still reaches the image checks.
#include "fuzz_images.h"
#include "fuzz_support.h"
#include "skelseg/core/error.h"
#include "skelseg/io/load_frame.h"
#include "skelseg/io/read_scan.h"

namespace skelseg::fuzz {

int fuzz_read_scan(const uint8_t* data, size_t size) {
  static const std::filesystem::path folder = [] {
    std::filesystem::path f = fresh_scratch_folder("scan");
    FuzzImages images = write_fuzz_images(f / "images");
    std::filesystem::create_directories(f / "depth");
    std::filesystem::create_directories(f / "color");
    std::filesystem::copy_file(images.depth_4x3, f / "depth/000000.png");
    std::filesystem::copy_file(images.depth_4x3, f / "depth/000001.png");
    std::filesystem::copy_file(images.color_4x3, f / "color/000000.png");
    return f;
  }();
  write_scratch("scan/scan.json", std::string(reinterpret_cast<const char*>(data), size));
  try {
    Scan scan = read_scan(folder / "scan.json");
    for (size_t i = 0; i < scan.frames.size() && i < 3; ++i) {
      load_depth(scan, i);
      load_color(scan, i);
    }
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace skelseg::fuzz
