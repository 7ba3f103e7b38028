// Runs one claimed spool job through the job runner (run_job) and says how it ended.
//
// In : the claimed manifest; the name it was dropped under (for errors: "SPOOL/incoming/
//      NAME.json") and the folder its relative paths are relative to (SPOOL/incoming/);
//      the daemon's cache folder (optional); the caller's hook on every stage event
//      (metrics, progress), and the job's name for its log lines.
// Out: JobOutcome: the report on success; on failure error.json's content:
//      {"format": "skelseg-job-error/1", "job", "exit_code" (2 bad input, 3 internal),
//       "class" ("bad input" | "internal"), "message", "file", "field" (bad input only),
//       "stage" ("manifest", "inputs", a pipeline stage id, or "outputs"), "item"
//       (a fan-out stage's item, when known), "wall_s"}.
// Never throws for a job's own failure (anything run_job throws becomes the outcome).
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "skelseg/pipeline/run_pipeline.h"
#include "skelseg/service/finish_job.h"

namespace skelseg {

struct SpoolJobSettings {
  std::string job_name;                         // the manifest's stem; in every log line
  std::string display_name;                     // the manifest as dropped
  std::filesystem::path relative_to;            // the incoming/ folder
  std::optional<std::filesystem::path> cache;   // the daemon's --cache
  std::optional<MemoryBudget> memory_budget;    // the daemon's --memory-budget; empty: the memory available at job start
  std::function<void(const StageEvent&)> on_stage_event;
};

JobOutcome run_spool_job(const std::filesystem::path& claimed_manifest, const SpoolJobSettings& settings);

}  // namespace skelseg
