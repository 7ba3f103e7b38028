// A spool job manifest (skelseg-job/1), read into the job runner's JobSpec.
//
// In : the manifest file, the name it is shown under in errors (the path it was dropped
//      at), and the folder its relative paths are relative to (the folder it was dropped
//      into: the spool's incoming/).
//      {"format": "skelseg-job/1", "scan": PATH, "annotations": PATH, "out": PATH,
//       "config": PATH (optional), "pipeline": PATH (optional)}
//      or, instead of "scan", a capture source recorded first (issue 7 item 3):
//      "capture": {"device": URI | FILE.oni | null (the first device), "board": PATH,
//                  "out": SCAN_DIR, "calibration": PATH (optional), "frames": N (optional),
//                  "min_frames": N (optional)}; the job then runs on the recorded scan.
// Out: a JobSpec with absolute-or-base-relative paths (no cache: the daemon's --cache);
//      for a capture job, *capture is set (spec.scan is then its out folder) — a caller
//      passing no `capture` gets an InputError for such a manifest.
// Errors: InputError naming the file and the JSON pointer: not an object, a wrong or
//      missing "format", a missing or empty path, an unknown key (named).
#pragma once

#include <filesystem>
#include <string>

#include <optional>

#include "skelseg/capture/capture_scan.h"
#include "skelseg/job/run_job.h"

namespace skelseg {

JobSpec read_job_manifest(const std::filesystem::path& file, const std::string& display_name,
                          const std::filesystem::path& relative_to,
                          std::optional<CaptureOptions>* capture = nullptr);

}  // namespace skelseg
