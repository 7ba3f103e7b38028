// A regression run (`skelseg regress`): every stored scan dataset through the pipeline,
// each result compared with the stored baseline, the verdict written for CI.
//
// In : RegressOptions. The datasets (read_regress_datasets.h) run as jobs (job/run_job.h)
//   with the same --config, at most `jobs` at once (a tbb::parallel_pipeline; each job
//   parallelises inside too), sharing one stage cache: options.cache, or OUT/cache, made
//   fresh on every run (a stage cache is keyed by stage versions, not by the code, so a
//   cache kept across code changes could hide a regression). Each job's outputs go to
//   OUT/runs/ID. Each result is checked (check_rig_outputs.h) and compared with the
//   baseline's entry (compare_rig_outputs.h) under the thresholds
//   (read_regress_thresholds.h; defaults when none is given).
// Out: OUT/junit.xml, OUT/summary.json, OUT/summary.html (write_junit_xml.h,
//   regress_summary_json.h, write_regress_html.h; before/after renders for each
//   regressed scan), each written atomically; the RegressSummary, whose exit_code() the
//   command returns. With update: after all runs, when every scan ran and every output
//   is valid, the baseline folder is replaced as a whole (write_regress_baseline.h) by
//   these outputs, with the source's version and commit (describe_source_commit.h); the
//   comparison with the previous baseline, if any, is still reported. Without update the
//   baseline is never written.
// Errors thrown (exit 2 before any job runs): InputError for a datasets folder,
//   thresholds file or config that is wrong, a missing or unreadable baseline (compare
//   mode), OUT/cache existing without being a regress cache. A scan's own failure (bad
//   scan, a crash) is not thrown: it is that scan's status, and the run goes on.
#pragma once

#include <filesystem>
#include <optional>

#include "skelseg/regress/regress_summary.h"

namespace skelseg {

struct RegressOptions {
  std::filesystem::path datasets;           // DIR of scans or DIR/datasets.json
  std::filesystem::path baseline;           // baseline folder (baseline.json + per-scan files)
  std::filesystem::path out = "skelseg-regress";  // run outputs, cache, reports
  std::optional<std::filesystem::path> cache;       // stage cache to use instead (must exist)
  std::optional<std::filesystem::path> config;      // options JSON for every job
  std::optional<std::filesystem::path> thresholds;  // thresholds JSON
  bool update = false;                      // rewrite the baseline from this run
  int jobs = 0;                             // scans at once; 0 = as many as cores
  int render_size = 320;                    // px, each before/after picture
};

RegressSummary run_regress(const RegressOptions& options);

}  // namespace skelseg
