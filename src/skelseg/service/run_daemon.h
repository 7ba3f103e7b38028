// skelsegd's main loop: claims spool jobs, runs them on a worker pool, files the results.
//
// In : DaemonOptions (below); `stop`, set by the caller's SIGTERM/SIGINT handler.
// Out: the exit code (0) once `stop` is set and the running jobs have finished: it stops
//      claiming, puts claimed-but-unstarted manifests back into incoming/, lets every
//      running job end in done/ or failed/, removes its running/ folder and returns.
// Loop: at start and every recover_interval_s, takes back jobs of dead daemons
//      (recover_orphaned_jobs); every poll_interval_s, claims manifests while a worker
//      is free (claim_next_job: never more claimed than workers, so daemons sharing a
//      spool share its jobs); with --listen, answers GET /healthz ("ok", or 503
//      "stopping") and /metrics (Prometheus text) in the same loop.
// A job's failure (bad manifest, bad input, an internal error) is the job's: it ends in
//      failed/ with error.json and the daemon carries on.
// Errors (before any job runs): InputError for a bad spool, --cache, --listen or
//      --workers; InternalError when running/ cannot be written.
#pragma once

#include <atomic>
#include <filesystem>
#include <optional>
#include <string>

#include "skelseg/core/memory_budget.h"

namespace skelseg {

struct DaemonOptions {
  std::filesystem::path spool;
  int workers = 1;                                // jobs run at once (each uses TBB inside)
  std::optional<std::filesystem::path> cache;     // shared stage cache folder (must exist)
  std::optional<MemoryBudget> memory_budget;      // per job; empty: the memory available when the job starts
  std::string listen;                             // "HOST:PORT" for /healthz and /metrics; "" = none
  double poll_interval_s = 0.2;                   // how often incoming/ is looked at
  double recover_interval_s = 5.0;                // how often running/ is checked for dead daemons
  // A job taken back from a dead daemon this many times is not run again but filed in
  // failed/ (error.json class "daemon died"): a job that crashes or OOM-kills its daemon
  // would otherwise be retried forever.
  int max_recoveries = 3;
};

int run_daemon(const DaemonOptions& options, const std::atomic<bool>& stop);

}  // namespace skelseg
