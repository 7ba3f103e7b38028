#include "skelseg/service/daemon_metrics.h"

namespace skelseg {

void record_stage(DaemonMetrics& metrics, const StageRecord& record) {
  std::lock_guard<std::mutex> lock(metrics.mutex);
  StageTotals& t = metrics.stages[record.name];
  t.seconds += record.wall_s;
  t.runs += 1;
  (record.hit ? t.hits : t.misses) += 1;
  (record.hit ? metrics.cache_hits : metrics.cache_misses) += 1;
}

}  // namespace skelseg
