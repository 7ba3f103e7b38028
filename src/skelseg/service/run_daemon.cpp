#include "skelseg/service/run_daemon.h"

#include <pthread.h>
#include <signal.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

#include "skelseg/core/error.h"
#include "skelseg/core/log.h"
#include "skelseg/pipeline/make_cache_directory.h"
#include "skelseg/service/claim_next_job.h"
#include "skelseg/service/daemon_metrics.h"
#include "skelseg/service/finish_job.h"
#include "skelseg/service/http_listener.h"
#include "skelseg/service/move_into_folder.h"
#include "skelseg/service/recover_orphaned_jobs.h"
#include "skelseg/service/register_owner.h"
#include "skelseg/service/run_spool_job.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace skelseg {

namespace {

// Claimed manifests waiting for a worker; `busy` counts them plus the running ones.
struct JobQueue {
  std::mutex mutex;
  std::condition_variable changed;
  std::deque<fs::path> pending;
  int busy = 0;
  bool closing = false;
};

void run_one(const fs::path& manifest, const SpoolPaths& spool, const DaemonOptions& options,
             DaemonMetrics& metrics) {
  const std::string job = manifest.stem().string();
  {
    std::lock_guard<std::mutex> lock(metrics.mutex);
    metrics.jobs_running += 1;
  }
  log_info("job_running", "job " + job + " running", {{"job", job}, {"manifest", manifest.string()}});
  SpoolJobSettings settings;
  settings.job_name = job;
  settings.display_name = (spool.incoming / manifest.filename()).string();
  settings.relative_to = spool.incoming;
  settings.cache = options.cache;
  settings.memory_budget = options.memory_budget;
  settings.on_stage_event = [&metrics](const StageEvent& e) {
    if (e.kind == StageEvent::Kind::finished && e.record) record_stage(metrics, *e.record);
  };
  const JobOutcome outcome = run_spool_job(manifest, settings);
  try {
    const fs::path filed = finish_job(spool, manifest, outcome);
    std::error_code rm;
    fs::remove(recovered_count_path(manifest), rm);
    if (outcome.succeeded) {
      log_info("job_done", "job " + job + " done",
               {{"job", job}, {"to", filed.string()}, {"wall_s", outcome.report.value("wall_s", 0.0)}});
    } else {
      const nlohmann::json& e = outcome.error;
      log_error("job_failed", "job " + job + " failed: " + e.value("message", ""),
                {{"job", job}, {"to", filed.string()}, {"exit_code", e.value("exit_code", 3)},
                 {"stage", e.value("stage", "")}});
    }
  } catch (const std::exception& e) {
    // The job stays in running/: the next daemon started here takes it back.
    log_error("job_not_filed", "job " + job + " ran but could not be filed: " + e.what(), {{"job", job}});
  }
  record_job(metrics, outcome.succeeded, outcome.succeeded ? 0 : outcome.error.value("exit_code", 3));
  std::lock_guard<std::mutex> lock(metrics.mutex);
  metrics.jobs_running -= 1;
}

HttpReply answer(const std::string& path, const DaemonMetrics& metrics) {
  if (path == "/healthz") {
    std::lock_guard<std::mutex> lock(metrics.mutex);
    if (metrics.stopping) return {503, "text/plain; charset=utf-8", "stopping\n"};
    return {200, "text/plain; charset=utf-8", "ok\n"};
  }
  if (path == "/metrics") return {200, "text/plain; version=0.0.4; charset=utf-8", prometheus_metrics_text(metrics)};
  return {404, "text/plain; charset=utf-8", "not found: try /healthz or /metrics\n"};
}

}  // namespace

int run_daemon(const DaemonOptions& options, const std::atomic<bool>& stop) {
  if (options.workers < 1) throw InputError("--workers", "", "expected at least 1 worker");
  const SpoolPaths spool = open_spool(options.spool);
  std::error_code ec;
  if (options.cache) make_cache_directory(*options.cache);
  const int listen_fd = options.listen.empty() ? -1 : open_http_listener(options.listen);
  const SpoolOwner me = this_process_owner();
  const fs::path owner_dir = register_owner(spool, me);

  DaemonMetrics metrics;
  metrics.workers = options.workers;
  nlohmann::json started = {{"spool", spool.root.string()}, {"workers", options.workers},
                            {"host", me.host}, {"pid", me.pid}, {"owner", owner_dir.filename().string()}};
  if (options.cache) started["cache"] = options.cache->string();
  if (listen_fd >= 0)
    started["listen"] = options.listen.substr(0, options.listen.rfind(':')) + ":" + std::to_string(bound_port(listen_fd));
  log_info("daemon_started", "skelsegd watching " + (spool.incoming).string(), started);

  // Workers are long-lived loops blocked on a queue, each running a whole job (which
  // parallelises inside with TBB); TBB's tasks do not promise to run concurrently, so
  // the pool is plain threads.
  // SIGTERM and SIGINT are for the main loop only: blocked in the workers (and in the TBB
  // threads their jobs start), so a signal never interrupts a job's I/O with EINTR.
  sigset_t stop_signals, previous_mask;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, &previous_mask);
  JobQueue queue;
  std::vector<std::thread> workers;
  for (int w = 0; w < options.workers; ++w) {
    workers.emplace_back([&] {
      for (;;) {
        fs::path manifest;
        {
          std::unique_lock<std::mutex> lock(queue.mutex);
          queue.changed.wait(lock, [&] { return !queue.pending.empty() || queue.closing; });
          if (queue.pending.empty()) return;
          manifest = queue.pending.front();
          queue.pending.pop_front();
        }
        try {
          run_one(manifest, spool, options, metrics);
        } catch (const std::exception& e) {  // never lose the daemon to one job
          log_error("job_crashed", std::string("job runner failed: ") + e.what(), {{"manifest", manifest.string()}});
        }
        std::lock_guard<std::mutex> lock(queue.mutex);
        queue.busy -= 1;
        queue.changed.notify_all();
      }
    });
  }
  pthread_sigmask(SIG_SETMASK, &previous_mask, nullptr);

  auto recover = [&] {
    try {
      for (const RecoveredJob& r : recover_orphaned_jobs(spool, owner_dir)) {
        if (r.times_recovered >= options.max_recoveries) {
          JobOutcome given_up;
          given_up.error = {{"format", "skelseg-job-error/1"},
                            {"job", r.manifest.stem().string()},
                            {"exit_code", int(kExitInternal)},
                            {"class", "daemon died"},
                            {"stage", "daemon"},
                            {"message", "the daemon running this job died " + std::to_string(r.times_recovered) +
                                            " times (a crash, kill -9, the OOM killer or a reboot); it is not run "
                                            "again (see --max-recoveries). Run it alone with skelseg run to see why"}};
          // A job that cannot be filed stays in running/ (never run, never lost); the
          // other recovered jobs are queued all the same.
          try {
            const fs::path filed = finish_job(spool, r.manifest, given_up);
            std::error_code rm;
            fs::remove(recovered_count_path(r.manifest), rm);
            log_error("job_given_up", "job " + r.manifest.stem().string() + " given up after its daemon died " +
                                          std::to_string(r.times_recovered) + " times",
                      {{"job", r.manifest.stem().string()}, {"to", filed.string()}, {"times", r.times_recovered}});
          } catch (const std::exception& e) {
            log_error("job_not_filed", "job " + r.manifest.stem().string() + " was given up but could not be filed: " +
                                           e.what(),
                      {{"job", r.manifest.stem().string()}});
            continue;
          }
          std::lock_guard<std::mutex> mlock(metrics.mutex);
          metrics.jobs_failed_internal += 1;
          continue;
        }
        log_warn("job_recovered", "took back job " + r.manifest.stem().string() + " from a dead daemon",
                 {{"job", r.manifest.stem().string()}, {"previous_owner", r.previous_owner}});
        std::lock_guard<std::mutex> lock(queue.mutex);
        queue.pending.push_back(r.manifest);
        queue.busy += 1;
        queue.changed.notify_one();
        std::lock_guard<std::mutex> mlock(metrics.mutex);
        metrics.jobs_recovered += 1;
      }
    } catch (const std::exception& e) {
      log_error("recover_failed", std::string("cannot take back dead daemons' jobs: ") + e.what());
    }
  };
  auto wait = [&](double seconds) {
    const int ms = static_cast<int>(seconds * 1000.0);
    if (listen_fd >= 0) answer_http_requests(listen_fd, ms, [&](const std::string& p) { return answer(p, metrics); });
    else std::this_thread::sleep_for(std::chrono::milliseconds(ms));
  };

  recover();
  Clock::time_point last_recover = Clock::now();
  while (!stop.load()) {
    if (std::chrono::duration<double>(Clock::now() - last_recover).count() >= options.recover_interval_s) {
      recover();
      last_recover = Clock::now();
    }
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(queue.mutex);
        if (queue.busy >= options.workers || stop.load()) break;
      }
      std::optional<fs::path> claimed;
      try {
        claimed = claim_next_job(spool, owner_dir);
      } catch (const std::exception& e) {
        log_error("claim_failed", e.what());
      }
      if (!claimed) break;
      log_info("job_claimed", "claimed job " + claimed->stem().string(), {{"job", claimed->stem().string()}});
      {
        std::lock_guard<std::mutex> mlock(metrics.mutex);
        metrics.jobs_claimed += 1;
      }
      std::lock_guard<std::mutex> lock(queue.mutex);
      queue.pending.push_back(*claimed);
      queue.busy += 1;
      queue.changed.notify_one();
    }
    wait(options.poll_interval_s);
  }

  // Stop: nothing new starts; unstarted claims go back; running jobs finish.
  std::deque<fs::path> unstarted;
  int running = 0;
  {
    std::lock_guard<std::mutex> lock(queue.mutex);
    queue.closing = true;
    unstarted.swap(queue.pending);
    queue.busy -= static_cast<int>(unstarted.size());
    running = queue.busy;
    queue.changed.notify_all();
  }
  {
    std::lock_guard<std::mutex> lock(metrics.mutex);
    metrics.stopping = true;
  }
  log_info("daemon_stopping", "stopping: no new jobs; waiting for " + std::to_string(running) + " running",
           {{"running", running}, {"returned", unstarted.size()}});
  for (const fs::path& manifest : unstarted) {
    try {
      std::error_code rm;
      fs::remove(recovered_count_path(manifest), rm);
      move_into_folder(manifest, spool.incoming);
    } catch (const std::exception& e) {
      log_error("unclaim_failed", e.what(), {{"manifest", manifest.string()}});
    }
  }
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(queue.mutex);
      if (queue.busy == 0) break;
    }
    wait(0.1);  // /metrics keeps answering while the last jobs finish
  }
  for (std::thread& t : workers) t.join();
  close_http_listener(listen_fd);
  // Empty now, unless a result could not be filed: then the folder stays for the next daemon.
  bool empty = true;
  for (const auto& left : fs::directory_iterator(owner_dir, ec))
    if (left.path().filename() != "owner.json") empty = false;
  if (empty) {
    fs::remove(owner_dir / "owner.json", ec);
    fs::remove(owner_dir, ec);
  }
  log_info("daemon_stopped", "skelsegd stopped", {{"done", metrics.jobs_done},
                                                  {"failed", metrics.jobs_failed_bad_input + metrics.jobs_failed_over_budget + metrics.jobs_failed_internal}});
  return kExitOk;
}

}  // namespace skelseg
