// A TUM RGB-D folder through read_scan: the input is four parts (fuzz_support.h's
// split_parts) written as depth.txt, rgb.txt, groundtruth.txt and intrinsics.K.txt (an
// empty part = the file is absent). The folder holds depth/1.png (640x480, 16-bit),
// depth/small.png (4x3) and rgb/1.png (4x3 RGB) for the lists to name.
#include "fuzz_images.h"
#include "fuzz_support.h"
#include "skelseg/core/error.h"
#include "skelseg/io/load_frame.h"
#include "skelseg/io/read_scan.h"

namespace skelseg::fuzz {

int fuzz_read_tum(const uint8_t* data, size_t size) {
  static const FuzzImages images = write_fuzz_images(scratch_dir() / "tum-images");
  const std::filesystem::path folder = fresh_scratch_folder("tum");
  std::filesystem::create_directories(folder / "depth");
  std::filesystem::create_directories(folder / "rgb");
  std::filesystem::create_symlink(images.depth_640x480, folder / "depth/1.png");
  std::filesystem::create_symlink(images.depth_4x3, folder / "depth/small.png");
  std::filesystem::create_symlink(images.color_4x3, folder / "rgb/1.png");
  const auto parts = split_parts(data, size, 4);
  const char* names[] = {"depth.txt", "rgb.txt", "groundtruth.txt", "intrinsics.K.txt"};
  for (size_t i = 0; i < parts.size(); ++i) {
    if (!parts[i].empty()) write_scratch(std::string("tum/") + names[i], parts[i]);
  }
  try {
    Scan scan = read_scan(folder);
    for (size_t i = 0; i < scan.frames.size() && i < 2; ++i) {
      load_depth(scan, i);
      load_color(scan, i);
    }
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace skelseg::fuzz
