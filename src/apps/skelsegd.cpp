// skelsegd: the spool daemon. Argument parsing, signals and logging only; the loop is
// run_daemon (src/skelseg/service/). Exit codes: 0 after SIGTERM/SIGINT once running
// jobs have finished, 2 bad options (the message names the option), 3 internal failure.
#include <signal.h>
#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <atomic>
#include <memory>

#include "skelseg/core/error.h"
#include "skelseg/core/log.h"
#include "skelseg/service/run_daemon.h"
#include "unknown_words.h"

using namespace skelseg;

namespace {
std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void request_stop(int) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "skelsegd: the spool daemon. Runs the job manifests (skelseg-job/1) dropped into SPOOL/incoming/ on a "
      "worker pool; each ends in SPOOL/done/NAME/ (job.json, report.json) or SPOOL/failed/NAME/ (job.json, "
      "error.json). SIGTERM or SIGINT: stop claiming, finish the running jobs, exit 0."};
  app.set_version_flag("--version", std::string("skelsegd ") + SKELSEG_VERSION);
  DaemonOptions options;
  std::string spool, cache, log_format = "human", log_level = "info";
  int threads = 0;
  app.add_option("--spool", spool, "Spool folder (incoming/, running/, done/, failed/ are made in it)")->required();
  app.add_option("--workers", options.workers, "Jobs run at once")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--max-recoveries", options.max_recoveries,
                 "A job whose daemon died this many times while running it is filed in failed/ instead of run again")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--cache", cache, "Stage cache folder shared by every job (made if missing)");
  std::string memory_budget;
  app.add_option("--memory-budget", memory_budget,
                 "Memory each job may use, e.g. 8G (0 = unlimited; default: the memory available when the job "
                 "starts). A job estimated to need more fails with exit code 4 in its error.json");
  app.add_option("--listen", options.listen, "HOST:PORT serving GET /healthz and /metrics (e.g. 127.0.0.1:9464; port 0 picks one)");
  app.add_option("--log-format", log_format, "human (default; text is the same) or json (one object per line, on stderr)")
      ->check(CLI::IsMember({"human", "text", "json"}));
  app.add_option("--log-level", log_level, "debug, info, warn or error")
      ->check(CLI::IsMember({"debug", "info", "warn", "error"}));
  app.add_option("--threads", threads, "Worker threads for all jobs together (0 = all cores)")->check(CLI::NonNegativeNumber);
  app.add_option("--poll-interval", options.poll_interval_s, "Seconds between looks at incoming/")
      ->capture_default_str()->check(CLI::PositiveNumber);
  if (const std::string unknown = unknown_words(app, argc, argv, "skelsegd"); !unknown.empty()) {
    std::cerr << unknown << "\nRun with --help for more information.\n";
    return kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }

  LogFormat format = LogFormat::kHuman;
  LogLevel level = LogLevel::kInfo;
  parse_log_format(log_format == "text" ? "human" : log_format, &format);
  parse_log_level(log_level, &level);
  setup_logging(format, level);
  std::unique_ptr<tbb::global_control> thread_limit;
  if (threads > 0)
    thread_limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);

  struct sigaction action {};
  action.sa_handler = request_stop;
  action.sa_flags = SA_RESTART;  // the main loop's poll() still wakes (it is never restarted)
  sigemptyset(&action.sa_mask);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
  signal(SIGPIPE, SIG_IGN);  // a /metrics client hanging up must not kill the daemon
  signal(SIGXFSZ, SIG_IGN);  // past a file-size limit, writes fail (EFBIG) and are reported

  options.spool = spool;
  if (!cache.empty()) options.cache = std::filesystem::path(cache);
  try {
    if (!memory_budget.empty())
      options.memory_budget = MemoryBudget{parse_byte_size(memory_budget, "--memory-budget"), "--memory-budget"};
    return run_daemon(options, g_stop);
  } catch (const InputError& e) {
    log_error("bad_input", e.what(), {{"file", e.file()}, {"field", e.field()}, {"exit_code", 2}});
    return kExitBadInput;
  } catch (const std::exception& e) {
    log_error("internal_error", e.what(), {{"exit_code", 3}});
    return kExitInternal;
  }
}
