// One libFuzzer executable per entry point: CMake compiles this file once per target with
// SKELSEG_FUZZ_ENTRY set to the entry's function name (fuzz/CMakeLists.txt).
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return skelseg::fuzz::SKELSEG_FUZZ_ENTRY(data, size);
}
