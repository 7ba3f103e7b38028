#include <cstdio>

#include "skelseg/service/daemon_metrics.h"

namespace skelseg {

namespace {
std::string label_value(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '\\') out += "\\\\";
    else if (c == '"') out += "\\\"";
    else if (c == '\n') out += "\\n";
    else out += c;
  }
  return out;
}

std::string number(double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", value);
  return buf;
}

void family(std::string& out, const std::string& name, const char* type, const char* help) {
  out += "# HELP " + name + " " + help + "\n# TYPE " + name + " " + type + "\n";
}
}  // namespace

std::string prometheus_metrics_text(const DaemonMetrics& m) {
  std::lock_guard<std::mutex> lock(m.mutex);
  std::string out;
  family(out, "skelsegd_workers", "gauge", "Worker threads running jobs.");
  out += "skelsegd_workers " + std::to_string(m.workers) + "\n";
  family(out, "skelsegd_jobs_running", "gauge", "Jobs being run now.");
  out += "skelsegd_jobs_running " + std::to_string(m.jobs_running) + "\n";
  family(out, "skelsegd_jobs_claimed_total", "counter", "Manifests claimed from incoming/.");
  out += "skelsegd_jobs_claimed_total " + std::to_string(m.jobs_claimed) + "\n";
  family(out, "skelsegd_jobs_recovered_total", "counter", "Jobs taken back from dead daemons.");
  out += "skelsegd_jobs_recovered_total " + std::to_string(m.jobs_recovered) + "\n";
  family(out, "skelsegd_jobs_done_total", "counter", "Jobs that ended in done/.");
  out += "skelsegd_jobs_done_total " + std::to_string(m.jobs_done) + "\n";
  family(out, "skelsegd_jobs_failed_total", "counter", "Jobs that ended in failed/, by exit-code class.");
  out += "skelsegd_jobs_failed_total{class=\"bad_input\"} " + std::to_string(m.jobs_failed_bad_input) + "\n";
  out += "skelsegd_jobs_failed_total{class=\"over_budget\"} " + std::to_string(m.jobs_failed_over_budget) + "\n";
  out += "skelsegd_jobs_failed_total{class=\"internal\"} " + std::to_string(m.jobs_failed_internal) + "\n";
  family(out, "skelsegd_cache_hits_total", "counter", "Stage runs answered by the cache.");
  out += "skelsegd_cache_hits_total " + std::to_string(m.cache_hits) + "\n";
  family(out, "skelsegd_cache_misses_total", "counter", "Stage runs computed (not in the cache, or no cache).");
  out += "skelsegd_cache_misses_total " + std::to_string(m.cache_misses) + "\n";
  family(out, "skelsegd_stage_seconds", "summary", "Wall seconds per stage run (a fan-out stage counts each item).");
  for (const auto& [stage, t] : m.stages) {
    const std::string label = "{stage=\"" + label_value(stage) + "\"}";
    out += "skelsegd_stage_seconds_sum" + label + " " + number(t.seconds) + "\n";
    out += "skelsegd_stage_seconds_count" + label + " " + std::to_string(t.runs) + "\n";
  }
  family(out, "skelsegd_stage_runs_total", "counter", "Stage runs by cache outcome.");
  for (const auto& [stage, t] : m.stages) {
    out += "skelsegd_stage_runs_total{stage=\"" + label_value(stage) + "\",cache=\"hit\"} " + std::to_string(t.hits) + "\n";
    out += "skelsegd_stage_runs_total{stage=\"" + label_value(stage) + "\",cache=\"miss\"} " + std::to_string(t.misses) + "\n";
  }
  return out;
}

}  // namespace skelseg
