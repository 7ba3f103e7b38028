// Writes a regression baseline (read_regress_baseline.h describes the layout) from a
// run's outputs, all at once: everything goes into a staging folder beside DIR, is
// fsynced, and replaces DIR in one rename (job/write_outputs.h's OutputFolder), so a
// killed update leaves the previous baseline or the new one, never a mix.
//
// In : DIR, the scans (id, the run folder holding report.json and the .glb it names,
//   the datasets folder the report's scan/annotation paths are made relative to), and
//   the record's fields besides "format" and "scans" (describe_source_commit.h, created
//   time, config). Out: the baseline.json record written.
// Errors: InputError when a run folder lacks report.json or its .glb (named), or DIR
//   exists and is not a folder; InternalError when the files cannot be written.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace skelseg {

struct BaselineScanSource {
  std::string id;
  std::filesystem::path run_dir;  // holds report.json and the .glb its "outputs" name
};

nlohmann::json write_regress_baseline(const std::filesystem::path& dir, const std::vector<BaselineScanSource>& scans,
                                      const std::filesystem::path& datasets_dir, nlohmann::json record);

}  // namespace skelseg
