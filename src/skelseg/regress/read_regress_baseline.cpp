#include "skelseg/regress/read_regress_baseline.h"

#include "skelseg/core/error.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/regress/read_regress_datasets.h"

namespace fs = std::filesystem;

namespace skelseg {

RegressBaseline read_regress_baseline(const fs::path& dir) {
  const fs::path file = dir / "baseline.json";
  std::error_code ec;
  if (!fs::exists(file, ec))
    throw InputError(file.string(), "", "no baseline here (run skelseg regress --update to create it)");
  RegressBaseline out;
  out.record = read_json_file(file);
  JsonRef root(out.record, file.string());
  if (!root.is_object()) root.fail("expected a skelseg-regress-baseline/1 object");
  if (root["format"].string() != kRegressBaselineFormat)
    root["format"].fail(std::string("expected \"") + kRegressBaselineFormat + "\", got \"" + root["format"].string() + "\"");
  JsonRef scans = root["scans"];
  if (!scans.is_array()) scans.fail("expected an array of scans");
  for (size_t i = 0; i < scans.size(); ++i) {
    JsonRef s = scans[i];
    if (!s.is_object()) s.fail("expected {\"id\", \"report\", ...}");
    const std::string id = s["id"].string();
    const std::string problem = regress_id_problem(id);
    if (!problem.empty()) s["id"].fail("scan id \"" + id + "\": " + problem);
    const fs::path report = (dir / s["report"].string()).lexically_normal();
    if (!fs::is_regular_file(report, ec)) s["report"].fail("no such file " + report.string());
    if (!out.reports.emplace(id, report).second) s["id"].fail("a second entry for \"" + id + "\"");
  }
  return out;
}

}  // namespace skelseg
