// Moves a claimed job, with its result, out of running/ into done/ or failed/.
//
// In : the spool; the claimed manifest (OWNER_DIR/NAME.json); the result: report.json's
//      content for a job that succeeded, or error.json's (skelseg-job-error/1) for one
//      that failed.
// Out: the job's final folder, done/NAME/ (job.json + report.json) or failed/NAME/
//      (job.json + error.json); "NAME-2", ... when the name is taken.
// Order, so that a kill at any point loses nothing and repeats nothing finished:
//   1. OWNER_DIR/.NAME.result/ is made and the result written (fsynced) into it;
//   2. the manifest is renamed into it as job.json (the job leaves running/);
//   3. the folder is renamed into done/ or failed/ (publish_result_folder).
// Killed before 2, the job is still a manifest in running/ and is run again; after 2,
// recover_orphaned_jobs finishes step 3.
// Errors: InternalError with the OS reason.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "skelseg/service/spool_paths.h"

namespace skelseg {

struct JobOutcome {
  bool succeeded = false;
  nlohmann::json report;  // succeeded: the job's report.json
  nlohmann::json error;   // failed: error.json (skelseg-job-error/1)
};

std::filesystem::path finish_job(const SpoolPaths& spool, const std::filesystem::path& claimed_manifest,
                                 const JobOutcome& outcome);

// Step 3 of finish_job: a complete OWNER_DIR/.NAME.result/ (job.json and report.json or
// error.json) into done/NAME or failed/NAME. Returns the final folder, or nullopt when
// the folder is not complete (no job.json: the job never left running/).
std::optional<std::filesystem::path> publish_result_folder(const SpoolPaths& spool,
                                                           const std::filesystem::path& result_dir);

}  // namespace skelseg
