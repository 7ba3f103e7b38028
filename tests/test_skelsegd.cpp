// skelsegd, the spool daemon, through real processes and signals: good and bad jobs end
// in done/ and failed/ (error.json names the problem, its exit-code class and stage) and
// the daemon carries on; SIGTERM mid-job finishes the job and exits 0; kill -9 then a
// restart takes the running job back; two daemons on one spool run every job exactly
// once; /healthz and /metrics answer with the counts of what happened. Plus the recovery
// of a dead daemon's folder (finished results published, half-made ones rerun) in-process.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "skelseg/service/recover_orphaned_jobs.h"
#include "skelseg/service/register_owner.h"
#include "skelseg/service/spool_owner.h"
#include "skelseg/service/spool_paths.h"
#include "skelseg/synth/synth_scan.h"
#include "support/small_synth_scan.h"
#include "support/child_process.h"
#include "support/http_client.h"
#include "support/testing.h"

namespace fs = std::filesystem;
using namespace skelseg;
using namespace skelseg::testing;

namespace {

fs::path skelsegd_binary() { return skelseg_binary().parent_path() / "skelsegd"; }

// A running daemon, killed at the end of the test if the test left it running.
struct Daemon {
  pid_t pid = -1;
  fs::path log;
  ~Daemon() {
    if (pid > 0 && ::kill(pid, 0) == 0) kill_and_reap(pid);
  }
  // The JSON log lines so far (a line being written is skipped).
  std::vector<nlohmann::json> lines() const {
    std::vector<nlohmann::json> out;
    std::ifstream in(log);
    std::string line;
    while (std::getline(in, line)) {
      nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
      if (!j.is_discarded()) out.push_back(j);
    }
    return out;
  }
  std::vector<nlohmann::json> events(const std::string& event) const {
    std::vector<nlohmann::json> out;
    for (const nlohmann::json& j : lines())
      if (j.value("event", "") == event) out.push_back(j);
    return out;
  }
  bool has_event(const std::string& event, const std::string& job = "") const {
    for (const nlohmann::json& j : events(event))
      if (job.empty() || j.value("job", "") == job) return true;
    return false;
  }
  int stop(int signal = SIGTERM) {
    ::kill(pid, signal);
    std::optional<int> code = wait_for_exit(pid, 60);
    if (!code) return -1;
    pid = -1;
    return *code;
  }
};

using skelseg::testing::HttpAnswer;

HttpAnswer http_get(int port, const std::string& path) { return skelseg::testing::http_request(port, "GET", path); }

// A Prometheus sample's value by its full name with labels, or -1.
double metric(const std::string& text, const std::string& sample) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(sample + " ", 0) == 0) return std::stod(line.substr(sample.size() + 1));
  return -1;
}

std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) names.insert(e.path().filename().string());
  return names;
}

class Skelsegd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<ScratchDir>("skelsegd");
    SynthResult r = small_synth_scan(dir_->path() / "scan");
    scan_ = r.scan_dir;
    annotations_ = r.annotations;
    nlohmann::json scan_json = nlohmann::json::parse(read_text(scan_ / "scan.json"));
    config_ = dir_->path() / "small.json";  // 64^3: a job of about a second
    write_text(config_, nlohmann::json({{"fusion", {{"volume", {{"use_scan_hint", false},
                                                               {"origin", scan_json["volume"]["origin"]},
                                                               {"size_m", scan_json["volume"]["size"]},
                                                               {"resolution", 64}}}}}})
                            .dump(2));
  }
  static void TearDownTestSuite() { dir_.reset(); }

  void SetUp() override {
    spool_ = dir_->path() / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(spool_ / "incoming");
  }

  // Drops a manifest into incoming/ the way users should: written hidden, then renamed.
  // Paths are relative to incoming/ (as the format allows).
  fs::path drop(const std::string& name, nlohmann::json manifest = nullptr) {
    const fs::path incoming = spool_ / "incoming";
    if (manifest.is_null())
      manifest = {{"format", "skelseg-job/1"},
                  {"scan", fs::relative(scan_, incoming).string()},
                  {"annotations", fs::relative(annotations_, incoming).string()},
                  {"config", fs::relative(config_, incoming).string()},
                  {"out", fs::relative(out(name), incoming).string()}};
    write_text(incoming / ("." + name + ".tmp"), manifest.is_string() ? manifest.get<std::string>() : manifest.dump(2));
    fs::rename(incoming / ("." + name + ".tmp"), incoming / (name + ".json"));
    return incoming / (name + ".json");
  }
  fs::path out(const std::string& name) const { return spool_.parent_path() / (spool_.filename().string() + "-out") / name; }

  std::unique_ptr<Daemon> start(std::vector<std::string> extra = {}, const std::string& tag = "d") {
    auto d = std::make_unique<Daemon>();
    d->log = spool_.parent_path() / (spool_.filename().string() + "-" + tag + ".log");
    std::vector<std::string> args = {skelsegd_binary().string(), "--spool", spool_.string(), "--log-format", "json",
                                     "--poll-interval", "0.05"};
    args.insert(args.end(), extra.begin(), extra.end());
    d->pid = spawn_process(args, d->log);
    EXPECT_TRUE(wait_until([&] { return d->has_event("daemon_started") || ::kill(d->pid, 0) != 0; }, 20))
        << read_text(d->log);
    return d;
  }

  size_t finished() const { return entries(spool_ / "done").size() + entries(spool_ / "failed").size(); }
  nlohmann::json error_of_job(const std::string& name) const {
    return nlohmann::json::parse(read_text(spool_ / "failed" / name / "error.json"));
  }

  static std::unique_ptr<ScratchDir> dir_;
  static fs::path scan_, annotations_, config_;
  fs::path spool_;
};
std::unique_ptr<ScratchDir> Skelsegd::dir_;
fs::path Skelsegd::scan_, Skelsegd::annotations_, Skelsegd::config_;

TEST_F(Skelsegd, GoodAndBadJobsEndInDoneAndFailedAndMetricsCountThem) {
  const fs::path cache = spool_.parent_path() / (spool_.filename().string() + "-cache");
  fs::create_directories(cache);
  drop("good");
  drop("bad_key", {{"format", "skelseg-job/1"}, {"scan", scan_.string()}, {"annotations", annotations_.string()},
                   {"out", out("bad_key").string()}, {"colour", "red"}});
  drop("bad_scan", {{"format", "skelseg-job/1"}, {"scan", (dir_->path() / "no-such-scan").string()},
                    {"annotations", annotations_.string()}, {"out", out("bad_scan").string()}});
  drop("bad_json", std::string("{\"format\": \"skelseg-job/1\", "));
  const fs::path bad_config = spool_ / "bad_config.json";
  write_text(bad_config, R"({"fusion": {"truncation_voxelz": 4}})");
  drop("bad_config", {{"format", "skelseg-job/1"}, {"scan", scan_.string()}, {"annotations", annotations_.string()},
                      {"config", bad_config.string()}, {"out", out("bad_config").string()}});

  auto d = start({"--workers", "2", "--cache", cache.string(), "--listen", "127.0.0.1:0"});
  ASSERT_TRUE(wait_until([&] { return finished() == 5; }, 40)) << read_text(d->log);

  // The good job: its manifest and report in done/, its outputs where it said.
  EXPECT_EQ(entries(spool_ / "done"), std::set<std::string>({"good"}));
  EXPECT_EQ(entries(spool_ / "done" / "good"), std::set<std::string>({"job.json", "report.json"}));
  nlohmann::json report = nlohmann::json::parse(read_text(spool_ / "done" / "good" / "report.json"));
  EXPECT_EQ(report["format"], "skelseg-report/1");
  EXPECT_TRUE(fs::exists(out("good") / report["outputs"]["glb"].get<std::string>()));
  EXPECT_EQ(nlohmann::json::parse(read_text(out("good") / "report.json"))["stages"], report["stages"]);

  // The bad ones: error.json names the file, the field, the class and the stage.
  EXPECT_EQ(entries(spool_ / "failed"), std::set<std::string>({"bad_key", "bad_scan", "bad_json", "bad_config"}));
  for (const char* name : {"bad_key", "bad_scan", "bad_json", "bad_config"})
    EXPECT_EQ(entries(spool_ / "failed" / name), std::set<std::string>({"job.json", "error.json"})) << name;
  nlohmann::json e = error_of_job("bad_key");
  EXPECT_EQ(e["format"], "skelseg-job-error/1");
  EXPECT_EQ(e["exit_code"], 2);
  EXPECT_EQ(e["class"], "bad input");
  EXPECT_EQ(e["stage"], "manifest");
  EXPECT_EQ(e["field"], "/colour");
  EXPECT_NE(e["message"].get<std::string>().find("incoming/bad_key.json"), std::string::npos) << e.dump();
  e = error_of_job("bad_scan");
  EXPECT_EQ(e["stage"], "inputs");
  EXPECT_EQ(e["exit_code"], 2);
  EXPECT_NE(e["file"].get<std::string>().find("no-such-scan"), std::string::npos) << e.dump();
  EXPECT_EQ(error_of_job("bad_json")["stage"], "manifest");
  e = error_of_job("bad_config");
  EXPECT_EQ(e["exit_code"], 2);
  EXPECT_NE(e["message"].get<std::string>().find("truncation_voxelz"), std::string::npos) << e.dump();
  EXPECT_EQ(e["file"], bad_config.string());

  // Bad jobs did not stop it: a job dropped now runs, from the cache (the same inputs).
  ASSERT_EQ(::kill(d->pid, 0), 0);
  drop("again", {{"format", "skelseg-job/1"}, {"scan", scan_.string()}, {"annotations", annotations_.string()},
                 {"config", config_.string()}, {"out", out("again").string()}});
  ASSERT_TRUE(wait_until([&] { return fs::exists(spool_ / "done" / "again" / "report.json"); }, 30)) << read_text(d->log);
  nlohmann::json again = nlohmann::json::parse(read_text(spool_ / "done" / "again" / "report.json"));
  size_t stages = again["stages"].size(), hits = 0;
  for (const auto& s : again["stages"]) hits += s["cache"] == "hit";
  EXPECT_EQ(hits, stages);

  // A progress line per stage, with the job's name; every line JSON.
  std::set<std::string> stages_logged;
  for (const nlohmann::json& j : d->events("stage_finished"))
    if (j.value("job", "") == "good") stages_logged.insert(j["stage"].get<std::string>());
  EXPECT_TRUE(stages_logged.count("fuse") && stages_logged.count("mesh") && stages_logged.count("skin"));
  {
    std::ifstream in(d->log);
    std::string line;
    while (std::getline(in, line)) EXPECT_FALSE(nlohmann::json::parse(line, nullptr, false).is_discarded()) << line;
  }

  // /healthz and /metrics.
  const std::string listen = d->events("daemon_started").at(0)["listen"].get<std::string>();
  const int port = std::stoi(listen.substr(listen.rfind(':') + 1));
  HttpAnswer health = http_get(port, "/healthz");
  EXPECT_EQ(health.status, 200);
  EXPECT_EQ(health.body, "ok\n");
  EXPECT_EQ(http_get(port, "/nothing").status, 404);
  HttpAnswer m = http_get(port, "/metrics");
  ASSERT_EQ(m.status, 200);
  EXPECT_EQ(metric(m.body, "skelsegd_jobs_done_total"), 2) << m.body;
  EXPECT_EQ(metric(m.body, "skelsegd_jobs_failed_total{class=\"bad_input\"}"), 4) << m.body;
  EXPECT_EQ(metric(m.body, "skelsegd_jobs_failed_total{class=\"internal\"}"), 0) << m.body;
  EXPECT_EQ(metric(m.body, "skelsegd_stage_seconds_count{stage=\"fuse\"}"), 2) << m.body;
  EXPECT_GT(metric(m.body, "skelsegd_stage_seconds_sum{stage=\"fuse\"}"), 0) << m.body;
  EXPECT_EQ(metric(m.body, "skelsegd_cache_hits_total"), double(hits)) << m.body;
  EXPECT_EQ(metric(m.body, "skelsegd_cache_misses_total"), double(stages)) << m.body;
  EXPECT_EQ(metric(m.body, "skelsegd_stage_runs_total{stage=\"fuse\",cache=\"hit\"}"), 1) << m.body;

  EXPECT_EQ(d->stop(SIGINT), 0) << read_text(d->log);
  EXPECT_TRUE(entries(spool_ / "running").empty());
}

TEST_F(Skelsegd, SigtermMidJobFinishesTheJobAndExitsZero) {
  drop("first");
  auto d = start({"--workers", "2"});
  ASSERT_TRUE(wait_until([&] { return d->has_event("job_started", "first"); }, 20)) << read_text(d->log);
  ASSERT_TRUE(entries(spool_ / "done").empty()) << "the job ended before the signal: the test proves nothing";
  ::kill(d->pid, SIGTERM);
  ASSERT_TRUE(wait_until([&] { return d->has_event("daemon_stopping"); }, 10)) << read_text(d->log);
  drop("late");  // after the signal: must not be claimed
  std::optional<int> code = wait_for_exit(d->pid, 60);
  ASSERT_TRUE(code) << read_text(d->log);
  d->pid = -1;
  EXPECT_EQ(*code, 0) << read_text(d->log);
  EXPECT_TRUE(fs::exists(spool_ / "done" / "first" / "report.json")) << read_text(d->log);
  EXPECT_TRUE(fs::exists(out("first") / "report.json"));
  EXPECT_TRUE(fs::exists(spool_ / "incoming" / "late.json"));
  EXPECT_FALSE(d->has_event("job_claimed", "late"));
  EXPECT_TRUE(entries(spool_ / "running").empty());
  EXPECT_TRUE(d->has_event("daemon_stopped"));
}

TEST_F(Skelsegd, KillNineThenRestartTakesTheRunningJobBack) {
  drop("victim");
  auto a = start({}, "a");
  ASSERT_TRUE(wait_until([&] { return a->has_event("job_started", "victim"); }, 20)) << read_text(a->log);
  const std::string owner_a = a->events("daemon_started").at(0)["owner"].get<std::string>();
  ::kill(a->pid, SIGKILL);
  ASSERT_TRUE(wait_for_exit(a->pid, 10));
  a->pid = -1;
  ASSERT_TRUE(entries(spool_ / "done").empty()) << "the job ended before the kill: the test proves nothing";
  ASSERT_TRUE(fs::exists(spool_ / "running" / owner_a / "victim.json"));
  EXPECT_TRUE(fs::exists(spool_ / "running" / owner_a / "owner.json"));

  auto b = start({}, "b");
  ASSERT_TRUE(wait_until([&] { return fs::exists(spool_ / "done" / "victim" / "report.json"); }, 30)) << read_text(b->log);
  std::vector<nlohmann::json> recovered = b->events("job_recovered");
  ASSERT_EQ(recovered.size(), 1u) << read_text(b->log);
  EXPECT_EQ(recovered[0]["job"], "victim");
  EXPECT_EQ(recovered[0]["previous_owner"], owner_a);
  EXPECT_FALSE(fs::exists(spool_ / "running" / owner_a));
  EXPECT_TRUE(fs::exists(out("victim") / "report.json"));
  EXPECT_EQ(b->stop(), 0);
  EXPECT_TRUE(entries(spool_ / "running").empty());
}

// A job whose daemon keeps dying under it (a crash, the OOM killer) is not retried
// forever: with --max-recoveries 2, the second daemon runs it again, the third files it
// in failed/ with the reason, and goes on with the other jobs.
TEST_F(Skelsegd, AJobWhoseDaemonKeepsDyingIsGivenUp) {
  drop("killer");
  const std::vector<std::string> options = {"--max-recoveries", "2"};
  for (const char* tag : {"first", "second"}) {
    auto d = start(options, tag);
    ASSERT_TRUE(wait_until([&] { return d->has_event("job_started", "killer"); }, 20)) << read_text(d->log);
    ::kill(d->pid, SIGKILL);
    ASSERT_TRUE(wait_for_exit(d->pid, 10));
    d->pid = -1;
    ASSERT_TRUE(entries(spool_ / "done").empty()) << "the job ended before the kill: the test proves nothing";
  }
  drop("after");
  auto third = start(options, "third");
  ASSERT_TRUE(wait_until([&] { return fs::exists(spool_ / "failed" / "killer" / "error.json"); }, 20))
      << read_text(third->log);
  const nlohmann::json error = error_of_job("killer");
  EXPECT_EQ(error["class"], "daemon died") << error.dump();
  EXPECT_EQ(error["exit_code"], 3);
  EXPECT_NE(error["message"].get<std::string>().find("died 2 times"), std::string::npos) << error.dump();
  EXPECT_TRUE(fs::exists(spool_ / "failed" / "killer" / "job.json"));
  EXPECT_FALSE(third->has_event("job_started", "killer"));
  ASSERT_TRUE(wait_until([&] { return fs::exists(spool_ / "done" / "after" / "report.json"); }, 30))
      << read_text(third->log);
  EXPECT_EQ(third->stop(), 0);
  EXPECT_TRUE(entries(spool_ / "running").empty());
}

TEST_F(Skelsegd, TwoDaemonsOnOneSpoolRunEveryJobExactlyOnce) {
  std::set<std::string> good, bad;
  for (int k = 0; k < 3; ++k) good.insert("good" + std::to_string(k));
  for (int k = 0; k < 24; ++k) bad.insert("fast_fail" + std::to_string(k));  // fail in a millisecond: claims race
  for (const std::string& name : good) drop(name);
  for (const std::string& name : bad)
    drop(name, {{"format", "skelseg-job/1"}, {"scan", "no-such-scan"}, {"annotations", "none.json"}, {"out", "x"}});
  auto a = start({"--workers", "2"}, "a");
  auto b = start({"--workers", "2"}, "b");
  ASSERT_TRUE(wait_until([&] { return finished() == good.size() + bad.size(); }, 50))
      << read_text(a->log) << read_text(b->log);
  EXPECT_EQ(entries(spool_ / "done"), good);
  std::set<std::string> failed = entries(spool_ / "failed");
  EXPECT_EQ(failed, bad);
  for (const std::string& name : good) EXPECT_TRUE(fs::exists(out(name) / "report.json")) << name;

  // Exactly once: every job ran in one daemon, one time.
  std::map<std::string, int> runs;
  for (const Daemon* d : {a.get(), b.get()})
    for (const nlohmann::json& j : d->events("job_running")) runs[j["job"].get<std::string>()] += 1;
  EXPECT_EQ(runs.size(), good.size() + bad.size());
  for (const auto& [job, n] : runs) EXPECT_EQ(n, 1) << job;
  EXPECT_TRUE(entries(spool_ / "incoming").empty());
  EXPECT_EQ(a->stop(), 0);
  EXPECT_EQ(b->stop(), 0);
  EXPECT_TRUE(entries(spool_ / "running").empty());
}

TEST_F(Skelsegd, BadOptionsAreNamedWithExitCodeTwo) {
  write_text(spool_ / "a-file", "x");
  CommandResult r = run_shell(skelsegd_binary().string() + " --spool " + (spool_ / "a-file").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("not a folder"), std::string::npos) << r.output;
  r = run_shell(skelsegd_binary().string() + " --spool " + spool_.string() + " --listen localhost:80x");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--listen"), std::string::npos) << r.output;
  // A missing cache is made (issue 26); one that is a file cannot be.
  write_text(spool_ / "cache-file", "x");
  r = run_shell(skelsegd_binary().string() + " --spool " + spool_.string() + " --cache " + (spool_ / "cache-file").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("cache-file"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("cache path is not a directory"), std::string::npos) << r.output;
  r = run_shell(skelsegd_binary().string() + " --spool " + spool_.string() + " --workers 0");
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

// A dead daemon's folder, made by hand: its owner is this process with another start
// time (a reused pid), so the test needs no real dead process.
TEST_F(Skelsegd, RecoveryPublishesFinishedResultsAndRerunsTheRest) {
  const SpoolPaths spool = open_spool(spool_);
  const SpoolOwner me = this_process_owner();
  SpoolOwner dead = me;
  dead.start_ticks += 1;
  ASSERT_FALSE(owner_is_alive(dead));
  ASSERT_TRUE(owner_is_alive(me));
  SpoolOwner elsewhere = me;
  elsewhere.host = me.host + "-other-host";
  elsewhere.pid = 1;
  ASSERT_TRUE(owner_is_alive(elsewhere)) << "another host's daemon cannot be judged from here";

  const fs::path dead_dir = register_owner(spool, dead);
  write_text(dead_dir / "a.json", "{}");                    // claimed, not finished: rerun
  fs::create_directories(dead_dir / ".b.result");           // finished and filed: published
  write_text(dead_dir / ".b.result" / "job.json", "{\"b\": 1}");
  write_text(dead_dir / ".b.result" / "report.json", "{}");
  fs::create_directories(dead_dir / ".c.result");           // killed while filing: rerun
  write_text(dead_dir / ".c.result" / "error.json", "{}");
  write_text(dead_dir / "c.json", "{\"c\": 1}");
  const fs::path other_dir = register_owner(spool, elsewhere);
  write_text(other_dir / "d.json", "{}");
  const fs::path my_dir = register_owner(spool, me);

  std::vector<RecoveredJob> recovered = recover_orphaned_jobs(spool, my_dir);
  std::set<std::string> names;
  for (const RecoveredJob& r : recovered) {
    names.insert(r.manifest.filename().string());
    EXPECT_EQ(r.manifest.parent_path(), my_dir);
    EXPECT_EQ(r.previous_owner, dead.folder_name());
  }
  EXPECT_EQ(names, std::set<std::string>({"a.json", "c.json"}));
  EXPECT_EQ(read_text(my_dir / "c.json"), "{\"c\": 1}");
  EXPECT_EQ(read_text(spool_ / "done" / "b" / "job.json"), "{\"b\": 1}");
  EXPECT_FALSE(fs::exists(dead_dir));
  EXPECT_TRUE(fs::exists(other_dir / "d.json"));
  EXPECT_TRUE(entries(spool_ / "failed").empty());
}

}  // namespace
