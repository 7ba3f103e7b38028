// A stored regression baseline (the folder `skelseg regress --update` writes).
//
// Layout of DIR:
//   baseline.json     {"format": "skelseg-regress-baseline/1", "skelseg_version", "commit",
//                      "commit_from", "dirty", "created_utc", "config", "config_digest",
//                      "scans": [{"id", "name", "report": "ID/report.json",
//                                 "glb": "ID/NAME.glb", "wall_s"}]}
//   ID/report.json    the job's report.json (scan and annotation paths made relative to
//                     the datasets folder)
//   ID/NAME.glb       the job's rig
// Nothing else is needed to compare: renders are made from the .glb.
// read_regress_baseline(dir): the record and, per scan id, its report.json path.
// Errors: InputError naming baseline.json (and the JSON pointer) when it is missing
//   ("run skelseg regress --update to create it"), does not parse, has another format,
//   a scan entry without id/report, a duplicate id, or a report file that is missing.
#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

namespace skelseg {

constexpr const char* kRegressBaselineFormat = "skelseg-regress-baseline/1";

struct RegressBaseline {
  nlohmann::json record;                                 // baseline.json
  std::map<std::string, std::filesystem::path> reports;  // id -> DIR/ID/report.json
};

RegressBaseline read_regress_baseline(const std::filesystem::path& dir);

}  // namespace skelseg
