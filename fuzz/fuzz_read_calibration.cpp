// A capture calibration file (skelseg-calibration/1) through read_calibration, which reads
// its intrinsics objects with read_intrinsics (the same reader as scan.json's).
#include "fuzz_support.h"
#include "skelseg/capture/read_calibration.h"
#include "skelseg/core/error.h"

namespace skelseg::fuzz {

int fuzz_read_calibration(const uint8_t* data, size_t size) {
  const auto file = write_scratch("calibration.json", std::string(reinterpret_cast<const char*>(data), size));
  try {
    read_calibration(file);
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace skelseg::fuzz
