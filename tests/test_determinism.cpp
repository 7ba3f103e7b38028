// Determinism (issue 8 item 4): the same scan, annotations and options give
// byte-identical .glb, .fbx and report.json (timings aside: the "wall_s" fields) for
// any number of worker threads, and whether a stage ran or came from the cache. A
// regression run can then trust that any difference is a real change.
//
// Each toy is run three times through the skelseg binary: with 1 thread and no cache,
// with 2 threads into a fresh cache, and with 3 threads from that cache (every stage
// a hit). On a machine with fewer cores TBB still runs the extra workers, so the
// reductions and task orders differ between the runs even there.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/testing.h"
#include "skelseg/synth/synth_scan.h"

namespace fs = std::filesystem;
using namespace skelseg;
using namespace skelseg::testing;

namespace {

// report.json without the fields that legitimately change between runs: stage times,
// output write times, and whether a stage ran or was a cache hit.
nlohmann::json report_without_timings(const fs::path& path) {
  nlohmann::json j = nlohmann::json::parse(read_text(path));
  std::function<void(nlohmann::json&)> strip = [&](nlohmann::json& v) {
    if (v.is_object()) {
      v.erase("wall_s");
      v.erase("cache");
      v.erase("why");
      for (auto& [key, child] : v.items()) strip(child);
    } else if (v.is_array()) {
      for (auto& child : v) strip(child);
    }
  };
  strip(j);
  return j;
}

struct DeterminismCase {
  const char* name;
  const char* toy;
  double tilt_deg;
};

void PrintTo(const DeterminismCase& c, std::ostream* os) { *os << c.name; }

class Determinism : public ::testing::TestWithParam<DeterminismCase> {};

TEST_P(Determinism, SameBytesForAnyThreadCountAndFromTheCache) {
  const DeterminismCase& c = GetParam();
  ScratchDir dir(std::string("determinism_") + c.name);
  SynthOptions o;
  o.toy = c.toy;
  o.seed = 11;
  o.cameras = 24;
  o.rings = 2;
  o.width = 160;
  o.height = 120;
  o.tilt_deg = c.tilt_deg;
  synth_scan(o, dir / "scan");
  const std::string config = (repo_dir() / "configs" / "draft.json").string();
  fs::create_directories(dir / "cache");

  auto run = [&](int threads, const std::string& out, bool cached) {
    std::vector<std::string> args = {"--threads", std::to_string(threads), "run",
                                     "--scan", (dir / "scan").string(),
                                     "--annotations", (dir / "scan" / "annotations.json").string(),
                                     "--config", config, "--out", (dir / out).string()};
    if (cached) {
      args.push_back("--cache");
      args.push_back((dir / "cache").string());
    }
    const CommandResult r = run_skelseg(args);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  };
  run(1, "one_thread", false);
  run(2, "two_threads_cold", true);
  run(3, "three_threads_warm", true);

  const std::string name = std::string("synth_") + c.toy + "_s11";
  for (const char* run_dir : {"two_threads_cold", "three_threads_warm"}) {
    for (const std::string& file : {name + ".glb", name + ".fbx"}) {
      const std::string a = read_text(dir / "one_thread" / file);
      const std::string b = read_text(dir / run_dir / file);
      ASSERT_FALSE(a.empty()) << file;
      EXPECT_TRUE(a == b) << file << " differs between one_thread and " << run_dir;
    }
  }
  // The reports agree on everything but the times and the cache status ("no cache",
  // "new", "hit"): a patch that is not empty lists the fields that differ.
  const nlohmann::json reference = report_without_timings(dir / "one_thread" / "report.json");
  for (const char* run_dir : {"two_threads_cold", "three_threads_warm"}) {
    const nlohmann::json patch =
        nlohmann::json::diff(reference, report_without_timings(dir / run_dir / "report.json"));
    EXPECT_TRUE(patch.empty()) << "report.json of " << run_dir << ": " << patch.dump();
  }
  const nlohmann::json warm = nlohmann::json::parse(read_text(dir / "three_threads_warm" / "report.json"));
  for (const auto& stage : warm.at("stages")) EXPECT_EQ(stage.at("cache"), "hit") << stage.dump();
}

INSTANTIATE_TEST_SUITE_P(Toys, Determinism,
                         ::testing::Values(DeterminismCase{"humanoid", "humanoid", 20.0},
                                           DeterminismCase{"quadruped", "quadruped", 20.0},
                                           DeterminismCase{"humanoid_tilted_30", "humanoid", 30.0}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
