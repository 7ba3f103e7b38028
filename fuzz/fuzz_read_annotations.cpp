// annotations.json through read_annotations, then check_annotations_against_scan against
// a two-frame 640x480 scan (the clicks' frame and pixel checks).
#include "fuzz_support.h"
#include "skelseg/core/error.h"
#include "skelseg/io/read_annotations.h"

namespace skelseg::fuzz {

int fuzz_read_annotations(const uint8_t* data, size_t size) {
  static const Scan scan = [] {
    Scan s;
    s.format = "skelseg-scan/1";
    s.name = "fuzz";
    s.depth_intrinsics = {640, 480, 570.0, 570.0, 319.5, 239.5, {}};
    s.color_intrinsics = s.depth_intrinsics;
    s.frames.resize(2);
    return s;
  }();
  const auto file = write_scratch("annotations.json", std::string(reinterpret_cast<const char*>(data), size));
  try {
    Annotations annotations = read_annotations(file);
    check_annotations_against_scan(annotations, scan);
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace skelseg::fuzz
