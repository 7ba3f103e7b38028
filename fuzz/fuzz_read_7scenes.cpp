// A 7-Scenes / 3DMatch folder through read_scan: the input is three parts (split_parts)
// written as camera-intrinsics.txt, frame-000000.pose.txt and frame-000001.pose.txt (an
// empty part = the file is absent). frame-000000 has a 640x480 depth image and a colour
// image, frame-000001 a 4x3 depth image. The folder is made once; each execution only
// replaces the three text files.
#include "fuzz_images.h"
#include "fuzz_support.h"
#include "skelseg/core/error.h"
#include "skelseg/io/load_frame.h"
#include "skelseg/io/read_scan.h"

namespace skelseg::fuzz {

int fuzz_read_7scenes(const uint8_t* data, size_t size) {
  static const std::filesystem::path folder = [] {
    const FuzzImages images = write_fuzz_images(scratch_dir() / "7scenes-images");
    std::filesystem::path f = fresh_scratch_folder("7scenes");
    std::filesystem::create_symlink(images.depth_640x480, f / "frame-000000.depth.png");
    std::filesystem::create_symlink(images.color_4x3, f / "frame-000000.color.png");
    std::filesystem::create_symlink(images.depth_4x3, f / "frame-000001.depth.png");
    return f;
  }();
  const auto parts = split_parts(data, size, 3);
  const char* names[] = {"camera-intrinsics.txt", "frame-000000.pose.txt", "frame-000001.pose.txt"};
  for (size_t i = 0; i < parts.size(); ++i) write_or_remove_scratch(std::string("7scenes/") + names[i], parts[i]);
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
