#include "skelseg/farm/read_farm_jobs.h"

#include <algorithm>
#include <set>

#include "skelseg/core/error.h"
#include "skelseg/core/json_reader.h"

namespace fs = std::filesystem;

namespace skelseg {

namespace {

fs::path absolute_path(const fs::path& p, const fs::path& base) {
  return (p.is_absolute() ? p : base / p).lexically_normal();
}

}  // namespace

std::vector<FarmJob> read_farm_manifest(const fs::path& file) {
  nlohmann::json doc = read_json_file(file);
  JsonRef root(doc, file.string());
  JsonRef jobs = root;
  if (root.is_object()) {
    root.only_keys({"jobs"});
    jobs = root["jobs"];
  }
  if (!jobs.is_array()) jobs.fail("expected an array of jobs (or {\"jobs\": [...]})");
  if (jobs.size() == 0) jobs.fail("no jobs");
  const fs::path base = fs::absolute(file).parent_path();
  std::vector<FarmJob> out;
  std::set<fs::path> outs;
  for (size_t i = 0; i < jobs.size(); ++i) {
    JsonRef j = jobs[i];
    if (!j.is_object()) j.fail("expected a job object");
    j.only_keys({"scan", "annotations", "out", "config", "pipeline"});
    FarmJob job;
    job.scan = absolute_path(j["scan"].string(), base);
    job.annotations = absolute_path(j["annotations"].string(), base);
    job.out = absolute_path(j["out"].string(), base);
    if (j.has("config")) job.config = absolute_path(j["config"].string(), base);
    if (j.has("pipeline")) job.pipeline = absolute_path(j["pipeline"].string(), base);
    if (!outs.insert(job.out).second) j["out"].fail("another job writes the same folder " + job.out.string());
    out.push_back(std::move(job));
  }
  return out;
}

std::vector<FarmJob> farm_jobs_in_folder(const fs::path& dir, const fs::path& out_root) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir.string(), "", "not a folder of scans");
  std::vector<fs::path> folders;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.is_directory() && fs::exists(entry.path() / "scan.json") && fs::exists(entry.path() / "annotations.json"))
      folders.push_back(entry.path());
  if (ec) throw InputError(dir.string(), "", "cannot be listed (" + ec.message() + ")");
  if (folders.empty()) throw InputError(dir.string(), "", "no subfolder holds both scan.json and annotations.json");
  std::sort(folders.begin(), folders.end());
  std::vector<FarmJob> out;
  const fs::path cwd = fs::current_path();
  for (const fs::path& f : folders) {
    FarmJob job;
    job.scan = absolute_path(f, cwd);
    job.annotations = job.scan / "annotations.json";
    job.out = absolute_path(out_root / f.filename(), cwd);
    out.push_back(std::move(job));
  }
  return out;
}

}  // namespace skelseg
