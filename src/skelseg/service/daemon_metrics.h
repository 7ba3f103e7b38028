// The daemon's counters, for /metrics, updated by the worker threads.
//
// record_stage: one finished stage run (seconds, cache hit or miss).
// record_job:   one job that ended (done, or failed with its exit code).
// prometheus_metrics_text: Prometheus text exposition format 0.0.4, e.g.
//   skelsegd_jobs_done_total 3
//   skelsegd_jobs_failed_total{class="bad_input"} 1   (and "over_budget", "internal")
//   skelsegd_stage_seconds_sum{stage="fuse"} 1.25   (and _count: runs)
//   skelsegd_cache_hits_total 7
#pragma once

#include <map>
#include <mutex>
#include <string>

#include "skelseg/pipeline/stage_record.h"

namespace skelseg {

struct StageTotals {
  double seconds = 0;
  long runs = 0, hits = 0, misses = 0;
};

struct DaemonMetrics {
  mutable std::mutex mutex;
  int workers = 0;
  int jobs_running = 0;
  long jobs_claimed = 0, jobs_recovered = 0, jobs_done = 0;
  long jobs_failed_bad_input = 0, jobs_failed_over_budget = 0, jobs_failed_internal = 0;
  long cache_hits = 0, cache_misses = 0;
  std::map<std::string, StageTotals> stages;  // by the pipeline's stage id
  bool stopping = false;
};

void record_stage(DaemonMetrics& metrics, const StageRecord& record);
void record_job(DaemonMetrics& metrics, bool succeeded, int exit_code);
std::string prometheus_metrics_text(const DaemonMetrics& metrics);

}  // namespace skelseg
