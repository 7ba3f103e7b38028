#include "skelseg/regress/run_regress.h"

#include <tbb/info.h>
#include <tbb/parallel_pipeline.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <map>
#include <mutex>
#include <set>

#include "skelseg/core/digest.h"
#include "skelseg/core/error.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/core/log.h"
#include "skelseg/io/read_annotations.h"
#include "skelseg/io/write_file_atomically.h"
#include "skelseg/job/run_job.h"
#include "skelseg/pipeline/make_cache_directory.h"
#include "skelseg/regress/check_rig_outputs.h"
#include "skelseg/regress/describe_source_commit.h"
#include "skelseg/regress/read_regress_baseline.h"
#include "skelseg/regress/regress_summary_json.h"
#include "skelseg/regress/render_before_after.h"
#include "skelseg/regress/write_junit_xml.h"
#include "skelseg/regress/write_regress_baseline.h"
#include "skelseg/regress/write_regress_html.h"

namespace fs = std::filesystem;

namespace skelseg {

namespace {

const char* kCacheMarker = ".skelseg-regress-cache";

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// OUT/cache, emptied: only a folder this command made (it holds the marker) is removed.
fs::path fresh_cache(const fs::path& out) {
  const fs::path dir = out / "cache";
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::exists(dir / kCacheMarker, ec))
      throw InputError(dir.string(), "", "exists and was not made by skelseg regress; remove it or pass --cache DIR");
    fs::remove_all(dir, ec);
    if (ec) throw InternalError("cannot clear " + dir.string() + ": " + ec.message());
  }
  fs::create_directories(dir);
  std::ofstream(dir / kCacheMarker) << "made by skelseg regress; emptied by every regress run\n";
  return dir;
}

std::vector<std::string> bone_names_of(const fs::path& annotations) {
  std::vector<std::string> out;
  const Annotations a = read_annotations(annotations);
  for (const auto& bone : a.tree.bones()) out.push_back(a.tree.bone_name(bone));
  return out;
}

// One scan: run, check, compare. Errors become the scan's status.
void regress_one(RegressScanResult& r, const RegressOptions& options, const fs::path& cache,
                 const RegressBaseline* baseline, const RegressThresholds& thresholds) {
  JobSpec spec;
  spec.scan = r.dataset.scan;
  spec.annotations = r.dataset.annotations;
  spec.out = r.run_dir;
  spec.config = options.config;
  spec.cache = cache;
  spec.log_fields = {{"regress_scan", r.dataset.id}};
  try {
    const JobResult job = run_job(spec);
    r.name = job.report.value("name", "");
    r.wall_s = job.report.value("wall_s", 0.0);
    RigOutputs now;
    try {
      now = read_rig_outputs((r.run_dir / "report.json").string());
    } catch (const InputError& e) {  // our own fresh output: not the user's input
      throw InternalError(std::string("the new outputs cannot be read back: ") + e.what());
    }
    const fs::path* baseline_report = nullptr;
    if (baseline)
      if (auto it = baseline->reports.find(r.dataset.id); it != baseline->reports.end()) baseline_report = &it->second;
    if (!baseline_report) {
      if (options.update) {
        // Nothing to compare with; still the new output must be valid to be stored.
        const std::vector<std::string> problems = rig_output_problems(now.rig, now.report, thresholds.weight_sum_tolerance);
        std::string text;
        for (const std::string& p : problems) text += (text.empty() ? "" : "; ") + p;
        r.comparison = RigComparison{};
        r.comparison->checks.push_back({"validity", double(problems.size()), 0, false, "", text});
        r.status = problems.empty() ? RegressStatus::updated : RegressStatus::regressed;
      } else {
        r.status = RegressStatus::no_baseline;
        r.error = "the baseline holds no entry \"" + r.dataset.id + "\" (run skelseg regress --update to add it)";
      }
      return;
    }
    r.baseline_dir = baseline_report->parent_path();
    const RigOutputs before = read_rig_outputs(baseline_report->string());
    r.comparison = compare_rig_outputs(now, before, bone_names_of(r.dataset.annotations), thresholds);
    if (options.update) {
      const bool valid = r.comparison->checks.front().passed();  // validity comes first
      r.status = valid ? RegressStatus::updated : RegressStatus::regressed;
    } else {
      r.status = r.comparison->regressed() ? RegressStatus::regressed : RegressStatus::passed;
    }
  } catch (const InputError& e) {
    r.status = RegressStatus::bad_input;
    r.error = e.what();
    r.error_file = e.file();
    r.error_field = e.field();
  } catch (const std::exception& e) {
    r.status = RegressStatus::internal;
    r.error = e.what();
  }
}

}  // namespace

RegressSummary run_regress(const RegressOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  RegressSummary summary;
  summary.started_utc = utc_now();
  summary.mode = options.update ? "update" : "compare";
  summary.datasets = fs::absolute(options.datasets).lexically_normal();
  summary.baseline_dir = fs::absolute(options.baseline).lexically_normal();
  summary.out = fs::absolute(options.out).lexically_normal();

  // 1. Everything the whole run depends on, checked before any job.
  const std::vector<RegressDataset> datasets = read_regress_datasets(options.datasets);
  if (options.thresholds) summary.thresholds = read_regress_thresholds(*options.thresholds);
  std::string config_digest;
  if (options.config) {
    read_json_file(*options.config);  // parses, or an InputError naming it
    summary.config = options.config->string();
    config_digest = Digest().file(*options.config).hex();
  }
  if (options.jobs < 0) throw InputError("--jobs", "", "expected 0 (as many as cores) or more");
  std::optional<RegressBaseline> baseline;
  std::error_code ec;
  if (!options.update || fs::exists(options.baseline / "baseline.json", ec)) {
    try {
      baseline = read_regress_baseline(summary.baseline_dir);
    } catch (const InputError& e) {
      if (!options.update) throw;
      summary.warnings.push_back(std::string("the previous baseline is unreadable and is replaced: ") + e.what());
    }
  }
  if (baseline) summary.baseline = baseline->record;
  if (fs::exists(summary.out, ec) && !fs::is_directory(summary.out, ec))
    throw InputError(summary.out.string(), "", "exists and is not a folder");
  if (options.cache) make_cache_directory(*options.cache);
  fs::create_directories(summary.out / "runs");
  const fs::path cache = options.cache ? *options.cache : fresh_cache(summary.out);

  // 2. The jobs, at most `jobs` at once.
  summary.scans.resize(datasets.size());
  for (size_t i = 0; i < datasets.size(); ++i) {
    summary.scans[i].dataset = datasets[i];
    summary.scans[i].run_dir = summary.out / "runs" / datasets[i].id;
  }
  const int cores = std::max(1, tbb::info::default_concurrency());
  const size_t jobs = size_t(std::min<int>(options.jobs > 0 ? options.jobs : cores, int(datasets.size())));
  log_info("regress_started", "regress: " + std::to_string(datasets.size()) + " scans",
           {{"datasets", summary.datasets.string()}, {"baseline", summary.baseline_dir.string()},
            {"jobs", jobs}, {"mode", summary.mode}, {"cache", cache.string()}});
  size_t next = 0;
  const RegressBaseline* compared = baseline ? &*baseline : nullptr;
  tbb::parallel_pipeline(
      std::max<size_t>(1, jobs),
      tbb::make_filter<void, size_t>(tbb::filter_mode::serial_in_order,
                                     [&](tbb::flow_control& fc) -> size_t {
                                       if (next == summary.scans.size()) {
                                         fc.stop();
                                         return 0;
                                       }
                                       return next++;
                                     }) &
          tbb::make_filter<size_t, void>(tbb::filter_mode::parallel, [&](size_t i) {
            RegressScanResult& r = summary.scans[i];
            regress_one(r, options, cache, compared, summary.thresholds);
            nlohmann::json fields = {{"regress_scan", r.dataset.id}, {"status", regress_status_name(r.status)},
                                     {"wall_s", r.wall_s}};
            if (!r.error.empty()) fields["error"] = r.error;
            if (r.comparison) {
              nlohmann::json failed = nlohmann::json::array();
              for (const RegressCheck* c : r.comparison->failed()) failed.push_back(c->message());
              fields["failed"] = failed;
            }
            if (r.status == RegressStatus::passed || r.status == RegressStatus::updated)
              log_info("regress_scan_done", r.dataset.id + ": " + regress_status_name(r.status), fields);
            else
              log_warn("regress_scan_done", r.dataset.id + ": " + regress_status_name(r.status), fields);
          }));

  // 3. Notes that do not gate.
  if (baseline) {
    std::set<std::string> ids;
    for (const RegressDataset& d : datasets) ids.insert(d.id);
    for (const auto& [id, report] : baseline->reports)
      if (!ids.count(id)) summary.warnings.push_back("the baseline holds \"" + id + "\", which is not among the datasets");
    const nlohmann::json& was = baseline->record;
    const std::string was_digest = was.contains("config_digest") && was["config_digest"].is_string()
                                       ? was["config_digest"].get<std::string>() : "";
    if (was_digest != config_digest)
      summary.warnings.push_back("the config differs from the one the baseline was made with (" +
                                 (was.contains("config") ? was["config"].dump() : std::string("none")) + ")");
  }

  // 4. --update: only when every scan ran and gave a valid output.
  if (options.update) {
    const bool all_ran = summary.count(RegressStatus::bad_input) == 0 && summary.count(RegressStatus::internal) == 0;
    summary.update_refused = summary.count(RegressStatus::regressed) > 0;
    if (all_ran && !summary.update_refused) {
      std::vector<BaselineScanSource> sources;
      for (const RegressScanResult& r : summary.scans) sources.push_back({r.dataset.id, r.run_dir});
      nlohmann::json record = describe_source_commit();
      record["created_utc"] = utc_now();
      record["config"] = options.config ? nlohmann::json(options.config->filename().string()) : nlohmann::json(nullptr);
      record["config_digest"] = options.config ? nlohmann::json(config_digest) : nlohmann::json(nullptr);
      summary.written_baseline = write_regress_baseline(options.baseline, sources, summary.datasets, record);
      log_info("regress_baseline_written", "baseline rewritten",
               {{"baseline", summary.baseline_dir.string()}, {"commit", summary.written_baseline["commit"]},
                {"commit_from", summary.written_baseline["commit_from"]}});
    } else if (summary.update_refused) {
      log_warn("regress_update_refused", "--update wrote nothing: a new output is not valid", {});
    }
  }

  // 5. The reports.
  std::map<std::string, std::vector<BeforeAfterView>> renders;
  for (const RegressScanResult& r : summary.scans) {
    if (!r.comparison || !r.comparison->regressed() || r.baseline_dir.empty()) continue;
    try {
      const RigOutputs now = read_rig_outputs((r.run_dir / "report.json").string());
      const RigOutputs before = read_rig_outputs((r.baseline_dir / "report.json").string());
      renders[r.dataset.id] = render_before_after(before.rig, now.rig, summary.thresholds.surface_p95_mm, options.render_size);
    } catch (const std::exception& e) {  // a picture must not hide the verdict
      summary.warnings.push_back("no renders for \"" + r.dataset.id + "\": " + e.what());
    }
  }
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_junit_xml(summary, summary.out / "junit.xml");
  write_file_atomically((summary.out / "summary.json").string(), regress_summary_json(summary).dump(2) + "\n");
  write_file_atomically((summary.out / "summary.html").string(), regress_html(summary, renders));
  log_info("regress_finished", "regress finished",
           {{"exit_code", summary.exit_code()}, {"passed", summary.count(RegressStatus::passed)},
            {"regressed", summary.count(RegressStatus::regressed)}, {"no_baseline", summary.count(RegressStatus::no_baseline)},
            {"bad_input", summary.count(RegressStatus::bad_input)}, {"internal", summary.count(RegressStatus::internal)},
            {"junit", (summary.out / "junit.xml").string()}, {"wall_s", summary.wall_s}});
  return summary;
}

}  // namespace skelseg
