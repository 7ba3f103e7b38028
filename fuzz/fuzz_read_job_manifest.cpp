// A spool job manifest (skelseg-job/1) through read_job_manifest, capture jobs included.
#include <optional>

#include "fuzz_support.h"
#include "skelseg/core/error.h"
#include "skelseg/service/read_job_manifest.h"

namespace skelseg::fuzz {

int fuzz_read_job_manifest(const uint8_t* data, size_t size) {
  const auto file = write_scratch("spool/incoming/job.json", std::string(reinterpret_cast<const char*>(data), size));
  try {
    std::optional<CaptureOptions> capture;
    read_job_manifest(file, "incoming/job.json", file.parent_path(), &capture);
  } catch (const InputError&) {
  }
  try {
    read_job_manifest(file, "incoming/job.json", file.parent_path());  // a caller taking no capture jobs
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace skelseg::fuzz
