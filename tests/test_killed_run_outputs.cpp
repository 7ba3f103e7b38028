// Outputs are never half-written: `skelseg run` killed with SIGKILL at random points
// (anywhere in the run, and inside the window where outputs are written and swapped in)
// leaves --out holding either the previous complete outputs or the new complete ones,
// byte for byte, never a truncated .glb or report and never a mix; with no previous
// outputs, none or the new ones. The next run removes what the killed ones left beside.
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "skelseg/job/write_outputs.h"
#include "skelseg/synth/synth_scan.h"
#include "support/small_synth_scan.h"
#include "support/child_process.h"
#include "support/testing.h"

namespace fs = std::filesystem;
using namespace skelseg;
using namespace skelseg::testing;

namespace {

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::set<std::string> names_in(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

// True when `out` is the complete output set `ref` (timings aside: report.json and
// report.html hold wall times, so they are parsed and checked whole rather than compared).
bool is_complete_copy_of(const fs::path& out, const fs::path& ref, std::string* why) {
  if (names_in(out) != names_in(ref)) {
    *why = "the files differ from the reference set";
    return false;
  }
  for (const std::string& name : names_in(ref)) {
    if (name == "report.json") {
      nlohmann::json got = nlohmann::json::parse(bytes_of(out / name), nullptr, false);
      nlohmann::json want = nlohmann::json::parse(bytes_of(ref / name));
      if (got.is_discarded()) {
        *why = "report.json does not parse";
        return false;
      }
      for (const char* key : {"format", "name", "outputs", "volume", "mesh"})
        if (got[key] != want[key]) {
          *why = std::string("report.json's ") + key + " differs";
          return false;
        }
    } else if (name == "report.html") {
      const std::string html = bytes_of(out / name);
      if (html.size() < 1000 || html.find("</html>") == std::string::npos) {
        *why = "report.html is cut short";
        return false;
      }
    } else if (bytes_of(out / name) != bytes_of(ref / name)) {
      *why = name + " differs from the reference";
      return false;
    }
  }
  for (const std::string& name : names_in(out)) {
    if (fs::path(name).extension() != ".glb") continue;
    tinygltf::TinyGLTF loader;
    tinygltf::Model model;
    std::string error, warning;
    if (!loader.LoadBinaryFromFile(&model, &error, &warning, (out / name).string())) {
      *why = name + " does not load: " + error;
      return false;
    }
  }
  return true;
}

class KilledRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<ScratchDir>("killed-run");
    SynthResult r = small_synth_scan(dir_->path() / "scan");
    scan_ = r.scan_dir;
    annotations_ = r.annotations;
    nlohmann::json scan_json = nlohmann::json::parse(read_text(scan_ / "scan.json"));
    // The built-in pipeline without its figures (the slowest stages, and not an output
    // writer of their own kind): the same output code, a shorter run.
    nlohmann::json pipeline = nlohmann::json::parse(read_text(repo_dir() / "pipelines" / "scan_to_rig.json"));
    nlohmann::json stages = nlohmann::json::array();
    for (const auto& stage : pipeline["stages"])
      if (stage["id"].get<std::string>().rfind("figures", 0) != 0) stages.push_back(stage);
    pipeline["stages"] = stages;
    pipeline["outputs"].erase("html");
    write_text(dir_->path() / "pipeline.json", pipeline.dump(2));
    // Two configs whose outputs differ: the "previous" and the "new" set.
    for (int resolution : {48, 64}) {
      const fs::path config = dir_->path() / ("res" + std::to_string(resolution) + ".json");
      write_text(config, nlohmann::json({{"fusion", {{"volume", {{"use_scan_hint", false},
                                                                {"origin", scan_json["volume"]["origin"]},
                                                                {"size_m", scan_json["volume"]["size"]},
                                                                {"resolution", resolution}}}}}})
                             .dump(2));
    }
  }
  static void TearDownTestSuite() { dir_.reset(); }

  static std::vector<std::string> run_args(const fs::path& out, const std::string& config) {
    return {skelseg_binary().string(), "--log-format", "json", "run", "--scan", scan_.string(),
            "--annotations", annotations_.string(), "--out", out.string(),
            "--config", (dir_->path() / (config + ".json")).string(),
            "--pipeline", (dir_->path() / "pipeline.json").string()};
  }
  static fs::path reference(const std::string& config) {
    const fs::path ref = dir_->path() / ("ref-" + config);
    if (!fs::exists(ref)) {
      std::vector<std::string> args = run_args(ref, config);
      CommandResult r = run_skelseg(std::vector<std::string>(args.begin() + 1, args.end()));
      EXPECT_EQ(r.exit_code, 0) << r.output;
    }
    return ref;
  }

  // Starts `skelseg run` into `out` and SIGKILLs it: after `delay_s`, or (when `in_writes`)
  // that long after its last stage finished, i.e. while outputs are written and swapped.
  static void run_and_kill(const fs::path& out, const std::string& config, double delay_s, bool in_writes) {
    const fs::path log = dir_->path() / "killed.log";
    fs::remove(log);
    pid_t pid = spawn_process(run_args(out, config), log);
    if (in_writes)
      wait_until([&] { return read_text(log).find("\"stage\":\"skin\"") != std::string::npos; }, 30);
    std::this_thread::sleep_for(std::chrono::duration<double>(delay_s));
    ::kill(pid, SIGKILL);
    ASSERT_TRUE(wait_for_exit(pid, 30));
  }

  static std::unique_ptr<ScratchDir> dir_;
  static fs::path scan_, annotations_;
};
std::unique_ptr<ScratchDir> KilledRun::dir_;
fs::path KilledRun::scan_, KilledRun::annotations_;

TEST_F(KilledRun, LeavesThePreviousOutputsOrTheNewOnesWhole) {
  const fs::path previous = reference("res48");
  // How long a run takes here, to spread the kills over it.
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path next = reference("res64");
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const unsigned seed = std::random_device{}();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> anywhere(0.1 * run_s, 1.0 * run_s), in_writes(0.0, 0.15 * run_s);
  const fs::path out = dir_->path() / "out";
  int kept_previous = 0, got_new = 0;
  for (int k = 0; k < 6; ++k) {
    fs::remove_all(out);
    fs::copy(previous, out);
    const bool writes = k % 2 == 1;
    const double delay = writes ? in_writes(rng) : anywhere(rng);
    run_and_kill(out, "res64", delay, writes);
    SCOPED_TRACE("seed " + std::to_string(seed) + ", kill " + std::to_string(k) + " after " + std::to_string(delay) +
                 " s" + (writes ? " past the last stage" : ""));
    ASSERT_TRUE(fs::is_directory(out)) << "the previous outputs are gone";
    std::string why_previous, why_new;
    if (is_complete_copy_of(out, previous, &why_previous)) ++kept_previous;
    else if (is_complete_copy_of(out, next, &why_new)) ++got_new;
    else FAIL() << "neither the previous outputs (" << why_previous << ") nor the new ones (" << why_new << ")";
  }
  std::cout << "one run " << run_s << " s; killed runs: " << kept_previous << " left the previous outputs, " << got_new
            << " the new ones\n";

  // With no previous outputs: none, or the new ones whole.
  const fs::path fresh = dir_->path() / "fresh";
  for (int k = 0; k < 2; ++k) {
    fs::remove_all(fresh);
    const double delay = in_writes(rng);
    run_and_kill(fresh, "res64", delay, true);
    SCOPED_TRACE("seed " + std::to_string(seed) + ", fresh kill after " + std::to_string(delay) + " s");
    std::string why;
    if (fs::exists(fresh)) {
      EXPECT_TRUE(is_complete_copy_of(fresh, next, &why)) << why;
    }
  }

  // The killed runs left staging folders beside `out`; the next run removes them.
  std::vector<std::string> args = run_args(out, "res64");
  CommandResult r = run_skelseg(std::vector<std::string>(args.begin() + 1, args.end()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::string why;
  EXPECT_TRUE(is_complete_copy_of(out, next, &why)) << why;
  for (const std::string& name : names_in(dir_->path()))
    EXPECT_TRUE(name.rfind(".out.", 0) != 0) << "left behind: " << name;
}

// Fifty kills with a shared cache (issue 9 item 3): at random points of runs that read
// and fill the cache, each killed run leaves the previous outputs or the new ones whole;
// afterwards the next run completes with outputs byte-identical to a run that was never
// killed, and no cache entry is found corrupt (entries are written whole or not at all),
// so none can be trusted but wrong.
// The sanitizer builds (SKELSEG_SANITIZER_BUILD, runs 3-10x slower) kill 12 times: they look
// for memory and thread errors on the kill paths; the fifty are the release build's.
#ifdef SKELSEG_SANITIZER_BUILD
constexpr int kKills = 12;
#else
constexpr int kKills = 50;
#endif

TEST_F(KilledRun, FiftyKillsWithACacheNeverLeaveAWrongEntry) {
  const fs::path previous = reference("res48");
  const fs::path next = reference("res64");
  const fs::path cache = dir_->path() / "kill-cache";
  fs::create_directories(cache);
  auto cached_args = [&](const fs::path& out) {
    std::vector<std::string> args = run_args(out, "res64");
    args.insert(args.end(), {"--cache", cache.string()});
    return args;
  };
  // A cold run's length, into a cache of its own, to spread the kills over.
  const fs::path timing_cache = dir_->path() / "timing-cache";
  fs::create_directories(timing_cache);
  const auto t0 = std::chrono::steady_clock::now();
  {
    std::vector<std::string> args = run_args(dir_->path() / "timing-out", "res64");
    args.insert(args.end(), {"--cache", timing_cache.string()});
    CommandResult r = run_skelseg(std::vector<std::string>(args.begin() + 1, args.end()));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const unsigned seed = std::random_device{}();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> delay_of(0.0, run_s);
  const fs::path out = dir_->path() / "kill-out";
  fs::remove_all(out);
  fs::copy(previous, out);
  const fs::path log = dir_->path() / "kill-cache.log";
  int finished = 0;
  for (int k = 0; k < kKills; ++k) {
    const double delay = delay_of(rng);
    fs::remove(log);
    const pid_t pid = spawn_process(cached_args(out), log);
    std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    ::kill(pid, SIGKILL);
    const std::optional<int> code = wait_for_exit(pid, 60);
    ASSERT_TRUE(code.has_value());
    if (*code == 0) ++finished;
    SCOPED_TRACE("seed " + std::to_string(seed) + ", kill " + std::to_string(k) + " after " + std::to_string(delay) + " s");
    std::string why_previous, why_new;
    ASSERT_TRUE(is_complete_copy_of(out, previous, &why_previous) || is_complete_copy_of(out, next, &why_new))
        << "neither the previous outputs (" << why_previous << ") nor the new ones (" << why_new << ")";
  }
  std::cout << "one cold run " << run_s << " s; " << finished << " of " << kKills << " runs finished before their kill\n";

  std::vector<std::string> args = cached_args(out);
  CommandResult r = run_skelseg(std::vector<std::string>(args.begin() + 1, args.end()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::string why;
  EXPECT_TRUE(is_complete_copy_of(out, next, &why)) << why;
  const nlohmann::json report = nlohmann::json::parse(read_text(out / "report.json"));
  for (const auto& stage : report.at("stages")) EXPECT_NE(stage.value("why", ""), "corrupt") << stage.dump();
  EXPECT_EQ(r.output.find("corrupt"), std::string::npos) << r.output;
}

// What killed writers leave beside an output folder, made by hand: only this host's
// entries whose pid is gone are theirs to clean; previous outputs moved aside by the
// two-rename fallback come back when nothing took their place.
TEST(KilledWriterLeftovers, AreRemovedAndMovedAsideOutputsPutBack) {
  ScratchDir dir("killed-writers");
  char host[256] = {};
  ASSERT_EQ(::gethostname(host, sizeof host - 1), 0);
  pid_t gone = spawn_process({"/bin/true"}, dir / "true.log");
  ASSERT_EQ(wait_for_exit(gone, 10).value_or(-1), 0);
  const std::string dead = std::string(host) + "-" + std::to_string(gone) + "-7";
  const std::string alive = std::string(host) + "-" + std::to_string(::getppid()) + "-7";
  const std::string other_host = "another-host-" + std::to_string(gone) + "-7";
  for (const std::string& name : {".out.tmp-" + dead, ".out.tmp-" + alive, ".out.tmp-" + other_host}) {
    fs::create_directories(dir / name);
    write_text(dir / name / "half.glb", "glTF");
  }
  fs::create_directories(dir / (".out.old-" + dead));
  write_text(dir / (".out.old-" + dead) / "report.json", "{\"previous\": true}");

  {
    OutputFolder folder(dir / "out");
    EXPECT_FALSE(fs::exists(dir / (".out.tmp-" + dead))) << "a dead writer's staging folder stays";
    EXPECT_TRUE(fs::exists(dir / (".out.tmp-" + alive))) << "a live writer's staging folder was removed";
    EXPECT_TRUE(fs::exists(dir / (".out.tmp-" + other_host))) << "another host's staging folder was removed";
    EXPECT_FALSE(fs::exists(dir / (".out.old-" + dead)));
    EXPECT_EQ(read_text(dir / "out" / "report.json"), "{\"previous\": true}") << "the previous outputs were not put back";
    folder.write_text("report.json", "{\"new\": true}");
    folder.commit();
  }
  EXPECT_EQ(read_text(dir / "out" / "report.json"), "{\"new\": true}");
  std::set<std::string> left = names_in(dir.path());
  EXPECT_EQ(left, std::set<std::string>({"out", "true.log", ".out.tmp-" + alive, ".out.tmp-" + other_host}));
}

}  // namespace
