// What a regression run found, scan by scan: the data behind its JUnit XML, JSON
// summary and HTML page (write_junit_xml.h, regress_summary_json.h, write_regress_html.h).
//
// Status of a scan:
//   passed       every gated check within its threshold
//   regressed    a check beyond its threshold (RigComparison::failed() says which)
//   no_baseline  the baseline holds no entry for this scan id (run --update to add it)
//   updated      --update: the baseline now holds this run's outputs (the comparison,
//                when a previous baseline existed, shows what the update changed)
//   bad_input    the scan, its annotations, the config or its baseline entry is wrong
//                (error_file / error_field name it)
//   internal     the run failed for another reason (a bug, a full disk)
// Exit code (exit_code()): 2 when any scan is bad_input, else 3 when any is internal,
// else 1 when any is regressed or no_baseline (or an update was refused), else 0.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "skelseg/regress/compare_rig_outputs.h"
#include "skelseg/regress/read_regress_datasets.h"
#include "skelseg/regress/read_regress_thresholds.h"

namespace skelseg {

enum class RegressStatus { passed, regressed, no_baseline, updated, bad_input, internal };

const char* regress_status_name(RegressStatus status);

struct RegressScanResult {
  RegressDataset dataset;
  std::string name;  // the scan's name (report.json "name"), empty when the run failed
  RegressStatus status = RegressStatus::internal;
  std::string error;                     // bad_input / internal / no_baseline: what happened
  std::string error_file, error_field;   // bad_input: where
  std::optional<RigComparison> comparison;
  double wall_s = 0;                     // this run's job time (report.json wall_s), s
  std::filesystem::path run_dir;         // the new outputs (out/runs/<id>)
  std::filesystem::path baseline_dir;    // the baseline's entry, when there is one
};

struct RegressSummary {
  std::string mode = "compare";           // "compare" or "update"
  std::filesystem::path datasets, baseline_dir, out;
  nlohmann::json baseline = nullptr;      // the compared baseline's baseline.json (null: none)
  nlohmann::json written_baseline = nullptr;  // --update: the record written (null: not written)
  RegressThresholds thresholds;
  std::string config;                      // the --config path, "" for the defaults
  std::vector<RegressScanResult> scans;    // in dataset id order
  std::vector<std::string> warnings;       // e.g. baseline entries with no dataset
  bool update_refused = false;             // --update found invalid outputs and wrote nothing
  double wall_s = 0;                       // the whole regression run, s
  std::string started_utc;                 // ISO 8601

  int exit_code() const;
  size_t count(RegressStatus status) const;
};

}  // namespace skelseg
