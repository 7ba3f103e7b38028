// A farm job list (a JSON array of jobs, or {"jobs": [...]}) through read_farm_manifest.
#include "fuzz_support.h"
#include "skelseg/core/error.h"
#include "skelseg/farm/read_farm_jobs.h"

namespace skelseg::fuzz {

int fuzz_read_farm_jobs(const uint8_t* data, size_t size) {
  const auto file = write_scratch("farm/jobs.json", std::string(reinterpret_cast<const char*>(data), size));
  try {
    read_farm_manifest(file);
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace skelseg::fuzz
