#include "skelseg/core/error.h"
#include "skelseg/service/daemon_metrics.h"

namespace skelseg {

void record_job(DaemonMetrics& metrics, bool succeeded, int exit_code) {
  std::lock_guard<std::mutex> lock(metrics.mutex);
  if (succeeded) metrics.jobs_done += 1;
  else if (exit_code == kExitBadInput) metrics.jobs_failed_bad_input += 1;
  else if (exit_code == kExitOverBudget) metrics.jobs_failed_over_budget += 1;
  else metrics.jobs_failed_internal += 1;
}

}  // namespace skelseg
