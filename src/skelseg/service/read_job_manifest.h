// A spool job manifest (skelseg-job/1), read into the job runner's JobSpec.
//
// In : the manifest file, the name it is shown under in errors (the path it was dropped
//      at), and the folder its relative paths are relative to (the folder it was dropped
//      into: the spool's incoming/).
//      {"format": "skelseg-job/1", "scan": PATH, "annotations": PATH, "out": PATH,
//       "config": PATH (optional), "pipeline": PATH (optional)}
// Out: a JobSpec with absolute-or-base-relative paths (no cache: the daemon's --cache).
// Errors: InputError naming the file and the JSON pointer: not an object, a wrong or
//      missing "format", a missing or empty path, an unknown key (named).
#pragma once

#include <filesystem>
#include <string>

#include "skelseg/job/run_job.h"

namespace skelseg {

JobSpec read_job_manifest(const std::filesystem::path& file, const std::string& display_name,
                          const std::filesystem::path& relative_to);

}  // namespace skelseg
