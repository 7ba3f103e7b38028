// The jobs of a farm array: from a manifest file, or from a folder of scans.
//
// read_farm_manifest(file): a JSON array of job objects (or {"jobs": [...]}), each
//   {"scan": DIR, "annotations": FILE, "out": DIR, "config": FILE?, "pipeline": FILE?},
//   the same fields as a skelsegd job manifest. Relative paths are relative to the
//   manifest's folder. Errors (InputError naming the file and JSON pointer): not an
//   array, no jobs, a missing or unknown field, a non-string path, two jobs with one out.
// farm_jobs_in_folder(dir, out_root): one job per immediate subfolder holding both
//   scan.json and annotations.json (as `skelseg synth` writes them), in name order,
//   out = out_root/<subfolder name>. No such subfolder is an InputError naming dir.
// Paths come back absolute and lexically normal.
#pragma once

#include <filesystem>
#include <vector>

#include "skelseg/farm/farm_job.h"

namespace skelseg {

std::vector<FarmJob> read_farm_manifest(const std::filesystem::path& file);
std::vector<FarmJob> farm_jobs_in_folder(const std::filesystem::path& dir, const std::filesystem::path& out_root);

}  // namespace skelseg
