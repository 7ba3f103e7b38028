// A regression run as JSON (summary.json), for scripts.
//
// {"format": "skelseg-regress-summary/1", "mode": "compare"|"update", "exit_code": 0..3,
//  "started_utc", "wall_s", "datasets", "baseline_dir", "out", "config",
//  "counts": {"passed": N, "regressed": N, ...}, "thresholds": {...},
//  "baseline": baseline.json of the compared baseline or null,
//  "written_baseline": --update's new record or null, "update_refused": bool,
//  "warnings": [...],
//  "scans": [{"id", "name", "status", "scan", "annotations", "outputs", "baseline",
//             "wall_s", "error": {"message", "file", "field"} (failed runs only),
//             "checks": [{"metric", "value", "limit", "at_least", "unit", "detail",
//                         "passed", "message"}],
//             "failed": ["metric", ...], "measures": {wall_s, baseline_wall_s, wall_ratio,
//             counts, surface_max_mm}}]}
// An unmeasurable value (+infinity) is written as null.
#pragma once

#include <nlohmann/json.hpp>

#include "skelseg/regress/regress_summary.h"

namespace skelseg {

nlohmann::json regress_summary_json(const RegressSummary& summary);

}  // namespace skelseg
