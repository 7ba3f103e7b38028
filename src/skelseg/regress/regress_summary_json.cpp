#include "skelseg/regress/regress_summary_json.h"

#include <cmath>

namespace skelseg {

namespace {

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

nlohmann::json regress_summary_json(const RegressSummary& summary) {
  nlohmann::json counts = nlohmann::json::object();
  for (RegressStatus s : {RegressStatus::passed, RegressStatus::regressed, RegressStatus::no_baseline,
                          RegressStatus::updated, RegressStatus::bad_input, RegressStatus::internal})
    counts[regress_status_name(s)] = summary.count(s);
  nlohmann::json scans = nlohmann::json::array();
  for (const RegressScanResult& s : summary.scans) {
    nlohmann::json j = {{"id", s.dataset.id},
                        {"name", s.name},
                        {"status", regress_status_name(s.status)},
                        {"scan", s.dataset.scan.string()},
                        {"annotations", s.dataset.annotations.string()},
                        {"outputs", s.run_dir.string()},
                        {"baseline", s.baseline_dir.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.baseline_dir.string())},
                        {"wall_s", s.wall_s}};
    if (!s.error.empty()) j["error"] = {{"message", s.error}, {"file", s.error_file}, {"field", s.error_field}};
    if (s.comparison) {
      nlohmann::json checks = nlohmann::json::array(), failed = nlohmann::json::array();
      for (const RegressCheck& c : s.comparison->checks) {
        checks.push_back({{"metric", c.metric}, {"value", finite_or_null(c.value)}, {"limit", c.limit},
                          {"at_least", c.at_least}, {"unit", c.unit}, {"detail", c.detail}, {"passed", c.passed()},
                          {"message", c.message()}});
        if (!c.passed()) failed.push_back(c.metric);
      }
      j["checks"] = checks;
      j["failed"] = failed;
      j["measures"] = s.comparison->measures;
    }
    scans.push_back(j);
  }
  return {{"format", "skelseg-regress-summary/1"},
          {"mode", summary.mode},
          {"exit_code", summary.exit_code()},
          {"started_utc", summary.started_utc},
          {"wall_s", summary.wall_s},
          {"datasets", summary.datasets.string()},
          {"baseline_dir", summary.baseline_dir.string()},
          {"out", summary.out.string()},
          {"config", summary.config},
          {"counts", counts},
          {"thresholds", regress_thresholds_json(summary.thresholds)},
          {"baseline", summary.baseline},
          {"written_baseline", summary.written_baseline},
          {"update_refused", summary.update_refused},
          {"warnings", summary.warnings},
          {"scans", scans}};
}

}  // namespace skelseg
