#include "skelseg/regress/write_regress_baseline.h"

#include <fstream>
#include <iterator>

#include "skelseg/core/error.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/job/write_outputs.h"
#include "skelseg/regress/read_regress_baseline.h"

namespace fs = std::filesystem;

namespace skelseg {

namespace {

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "cannot be read");
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A path in a report made relative to the datasets folder: the baseline is committed
// and must not carry one machine's absolute paths.
void relativise(nlohmann::json& report, const char* section, const fs::path& datasets_dir) {
  if (!report.contains(section) || !report[section].is_object() || !report[section].contains("path")) return;
  nlohmann::json& p = report[section]["path"];
  if (!p.is_string()) return;
  const fs::path abs = fs::absolute(p.get<std::string>()).lexically_normal();
  const fs::path rel = abs.lexically_relative(datasets_dir);
  if (!rel.empty() && *rel.begin() != "..") p = rel.generic_string();
}

}  // namespace

nlohmann::json write_regress_baseline(const fs::path& dir, const std::vector<BaselineScanSource>& scans,
                                      const fs::path& datasets_dir, nlohmann::json record) {
  OutputFolder folder(dir);
  const fs::path datasets = fs::absolute(datasets_dir).lexically_normal();
  nlohmann::json entries = nlohmann::json::array();
  for (const BaselineScanSource& s : scans) {
    const fs::path report_path = s.run_dir / "report.json";
    nlohmann::json report = read_json_file(report_path);
    JsonRef root(report, report_path.string());
    const std::string glb = root["outputs"]["glb"].string();
    const std::string name = root["name"].string();
    relativise(report, "scan", datasets);
    relativise(report, "annotations", datasets);
    const fs::path target = folder.staging() / s.id;
    fs::create_directories(target);
    write_file_synced(target / "report.json", report.dump(2) + "\n");
    write_file_synced(target / glb, read_bytes(s.run_dir / glb));
    entries.push_back({{"id", s.id},
                       {"name", name},
                       {"report", s.id + "/report.json"},
                       {"glb", s.id + "/" + glb},
                       {"wall_s", report.value("wall_s", 0.0)}});
  }
  record["format"] = kRegressBaselineFormat;
  record["scans"] = entries;
  folder.write_text("baseline.json", record.dump(2) + "\n");
  folder.commit();
  return record;
}

}  // namespace skelseg
