// The depth and colour image path: arbitrary bytes as a frame's depth and colour file,
// decoded by load_depth / load_color against intrinsics whose size the input's first
// four bytes choose (width, height 1..512 each: bigger frames only slow the fuzzer down),
// so size mismatches are exercised too.
#include "fuzz_support.h"
#include "skelseg/core/error.h"
#include "skelseg/io/load_frame.h"

namespace skelseg::fuzz {

int fuzz_load_frame(const uint8_t* data, size_t size) {
  if (size < 4) return 0;
  const int width = 1 + ((data[0] | (data[1] << 8)) % 512);
  const int height = 1 + ((data[2] | (data[3] << 8)) % 512);
  const std::string bytes(reinterpret_cast<const char*>(data + 4), size - 4);
  Scan scan;
  scan.format = "skelseg-scan/1";
  scan.depth_intrinsics = {width, height, 500.0, 500.0, width / 2.0, height / 2.0, {}};
  scan.color_intrinsics = scan.depth_intrinsics;
  ScanFrame frame;
  frame.depth = write_scratch("frame/depth.png", bytes);
  frame.color = write_scratch("frame/color.jpg", bytes);
  scan.frames.push_back(frame);
  try {
    load_depth(scan, 0);
  } catch (const InputError&) {
  }
  try {
    load_color(scan, 0);
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace skelseg::fuzz
