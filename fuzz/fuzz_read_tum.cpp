// A TUM RGB-D folder through read_scan: the input is four parts (fuzz_support.h's
// split_parts) written as depth.txt, rgb.txt, groundtruth.txt and intrinsics.K.txt (an
// empty part = the file is absent). The folder holds depth/1.png (640x480, 16-bit),
// depth/small.png (4x3) and rgb/1.png (4x3 RGB) for the lists to name. The folder and its
// images are made once; each execution only replaces the four text files (rebuilding the
// folder was most of an execution's system calls).
#include "fuzz_images.h"
#include "fuzz_support.h"
#include "skelseg/core/error.h"
#include "skelseg/io/load_frame.h"
#include "skelseg/io/read_scan.h"

namespace skelseg::fuzz {

int fuzz_read_tum(const uint8_t* data, size_t size) {
  static const std::filesystem::path folder = [] {
    const FuzzImages images = write_fuzz_images(scratch_dir() / "tum-images");
    std::filesystem::path f = fresh_scratch_folder("tum");
    std::filesystem::create_directories(f / "depth");
    std::filesystem::create_directories(f / "rgb");
    std::filesystem::create_symlink(images.depth_640x480, f / "depth/1.png");
    std::filesystem::create_symlink(images.depth_4x3, f / "depth/small.png");
    std::filesystem::create_symlink(images.color_4x3, f / "rgb/1.png");
    return f;
  }();
  const auto parts = split_parts(data, size, 4);
  const char* names[] = {"depth.txt", "rgb.txt", "groundtruth.txt", "intrinsics.K.txt"};
  for (size_t i = 0; i < parts.size(); ++i) write_or_remove_scratch(std::string("tum/") + names[i], parts[i]);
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
