#include "skelseg/service/run_spool_job.h"

#include <chrono>
#include <mutex>
#include <regex>
#include <set>

#include "skelseg/core/error.h"
#include "skelseg/job/run_job.h"
#include "skelseg/service/read_job_manifest.h"

namespace fs = std::filesystem;

namespace skelseg {

namespace {
// Where a job was when it failed, from the stage events it had seen.
struct StageTracker {
  std::mutex mutex;
  bool any_event = false;
  std::set<std::pair<std::string, std::string>> in_flight;  // (stage, item)
};

// run_pipeline names the failing stage in its message: "stage 'ID'" or "stage 'ID', item 'X'".
void stage_from_message(const std::string& message, nlohmann::json& error) {
  static const std::regex pattern("stage '([^']+)'(, item '([^']+)')?");
  std::smatch m;
  if (!std::regex_search(message, m, pattern)) return;
  error["stage"] = m[1].str();
  if (m[3].matched) error["item"] = m[3].str();
}
}  // namespace

JobOutcome run_spool_job(const fs::path& claimed_manifest, const SpoolJobSettings& settings) {
  const auto t0 = std::chrono::steady_clock::now();
  JobOutcome outcome;
  StageTracker tracker;
  bool manifest_read = false, capturing = false;
  nlohmann::json error = {{"format", "skelseg-job-error/1"}, {"job", settings.job_name}};
  try {
    std::optional<CaptureOptions> capture;
    JobSpec spec = read_job_manifest(claimed_manifest, settings.display_name, settings.relative_to, &capture);
    manifest_read = true;
    if (capture) {  // a capture source: record the scan first, then run on it
      capturing = true;
      capture_scan(*capture);
      capturing = false;
    }
    spec.cache = settings.cache;
    spec.log_fields = {{"job", settings.job_name}};
    spec.memory_budget = settings.memory_budget;
    spec.on_stage_event = [&](const StageEvent& e) {
      {
        std::lock_guard<std::mutex> lock(tracker.mutex);
        tracker.any_event = true;
        if (e.kind == StageEvent::Kind::started) tracker.in_flight.insert({e.id, e.item});
        else tracker.in_flight.erase({e.id, e.item});
      }
      if (settings.on_stage_event) settings.on_stage_event(e);
    };
    JobResult result = run_job(spec);
    outcome.succeeded = true;
    outcome.report = std::move(result.report);
    return outcome;
  } catch (const OverBudgetError& e) {
    error.update({{"exit_code", int(kExitOverBudget)}, {"class", "over budget"}, {"message", e.what()},
                  {"file", e.file()}, {"field", e.field()}});
  } catch (const InputError& e) {
    error.update({{"exit_code", int(kExitBadInput)}, {"class", "bad input"}, {"message", e.what()},
                  {"file", e.file()}, {"field", e.field()}});
  } catch (const std::exception& e) {  // InternalError and anything else: exit code 3
    error.update({{"exit_code", int(kExitInternal)}, {"class", "internal"}, {"message", e.what()}});
  } catch (...) {
    error.update({{"exit_code", int(kExitInternal)}, {"class", "internal"}, {"message", "unknown exception"}});
  }
  // The stage: named by the runner's message; else the phase the job was in.
  {
    std::lock_guard<std::mutex> lock(tracker.mutex);
    if (!manifest_read) error["stage"] = "manifest";
    else if (capturing) error["stage"] = "capture";
    else if (!tracker.any_event) error["stage"] = "inputs";
    else if (!tracker.in_flight.empty()) {
      error["stage"] = tracker.in_flight.begin()->first;
      if (!tracker.in_flight.begin()->second.empty()) error["item"] = tracker.in_flight.begin()->second;
    } else error["stage"] = "outputs";
  }
  stage_from_message(error["message"].get<std::string>(), error);
  error["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  outcome.error = std::move(error);
  return outcome;
}

}  // namespace skelseg
