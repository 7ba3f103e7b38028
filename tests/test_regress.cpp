// `skelseg regress` end to end, as the project's own CI runs it: three synthetic scans
// from `skelseg synth` with fixed seeds (a humanoid, a quadruped, and a humanoid in a
// world tilted by 35 degrees), 24 views at 160x120, fused on a coarse 32^3 grid
// (tests/data/regress/config.json), compared with the baseline committed in
// tests/data/regress_baseline/. A change that moves any of these meshes fails
// CommittedBaselineComparesClean; when the change is meant, rewrite the baseline with
//   SKELSEG_UPDATE_REGRESS_BASELINE=1 build/test_regress --gtest_filter='*UpdateCommittedBaseline*'
// and commit it (the review then shows the new baseline.json and files).
// The other tests show the run can fail: a changed option and a perturbed baseline are
// reported as regressed (exit 1) with the metric named, bad input exits 2, and --update
// writes a baseline that then compares clean.
#include <gtest/gtest.h>

#include <fstream>
#include <memory>

#include "skelseg/core/json_reader.h"
#include "skelseg/io/write_gltf.h"
#include "skelseg/regress/read_glb_rig.h"
#include "support/testing.h"

namespace skelseg {
namespace {

namespace fs = std::filesystem;
using testing::read_text;
using testing::repo_dir;
using testing::run_shell;
using testing::run_skelseg;
using testing::ScratchDir;
using testing::write_text;

struct SynthScan {
  const char* id;
  const char* toy;
  const char* seed;
  const char* tilt;
};
const SynthScan kScans[] = {{"humanoid", "humanoid", "11", "0"},
                            {"quadruped", "quadruped", "12", "0"},
                            {"humanoid_tilted", "humanoid", "13", "35"}};

fs::path committed_baseline() { return repo_dir() / "tests/data/regress_baseline"; }
fs::path test_config() { return repo_dir() / "tests/data/regress/config.json"; }

class Regress : public ::testing::Test {
 protected:
  // The datasets, made on first use, once per test process (each ctest entry is one).
  static fs::path datasets() {
    if (!scratch_) {
      scratch_ = new ScratchDir("regress_datasets");
      for (const SynthScan& s : kScans) {
        const auto r = run_skelseg({"synth", "--out", (scratch_->path() / "datasets" / s.id).string(), "--toy", s.toy,
                                    "--seed", s.seed, "--cameras", "24", "--rings", "2", "--width", "160", "--height",
                                    "120", "--tilt-deg", s.tilt});
        EXPECT_EQ(r.exit_code, 0) << r.output;
      }
    }
    return scratch_->path() / "datasets";
  }
  static void TearDownTestSuite() {
    delete scratch_;
    scratch_ = nullptr;
  }

  // skelseg regress over the datasets with the test config (and more arguments).
  static testing::CommandResult regress(const fs::path& baseline, const fs::path& out,
                                        std::vector<std::string> more = {}) {
    std::vector<std::string> args = {"regress", "--datasets", datasets().string(), "--baseline", baseline.string(),
                                     "--out", out.string(), "--jobs", "2"};
    if (std::find(more.begin(), more.end(), "--config") == more.end()) {
      args.push_back("--config");
      args.push_back(test_config().string());
    }
    args.insert(args.end(), more.begin(), more.end());
    return run_skelseg(args);
  }

  static nlohmann::json scan_of(const nlohmann::json& summary, const std::string& id) {
    for (const auto& s : summary["scans"])
      if (s["id"] == id) return s;
    ADD_FAILURE() << "no scan " << id;
    return nullptr;
  }

  static ScratchDir* scratch_;
};
ScratchDir* Regress::scratch_ = nullptr;

// A JUnit file any XML parser reads, with one testcase per scan.
void expect_well_formed_junit(const fs::path& junit, int failures) {
  const auto r = run_shell("/usr/bin/python3 -c \"import sys, xml.etree.ElementTree as E; t = E.parse(sys.argv[1]).getroot(); "
                           "s = t.find('testsuite'); print(len(s.findall('testcase')), s.get('failures'))\" " +
                           junit.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "3 " + std::to_string(failures) + "\n");
}

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST_F(Regress, UpdateCommittedBaselineWhenAsked) {
  const char* update = std::getenv("SKELSEG_UPDATE_REGRESS_BASELINE");
  if (!update || std::string(update) != "1") GTEST_SKIP() << "set SKELSEG_UPDATE_REGRESS_BASELINE=1 to rewrite it";
  ScratchDir out("regress_update_committed");
  const auto r = regress(committed_baseline(), out.path(), {"--update"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

TEST_F(Regress, CommittedBaselineComparesClean) {
  ScratchDir out("regress_clean");
  const std::string before = file_bytes(committed_baseline() / "baseline.json");
  const auto r = regress(committed_baseline(), out.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_well_formed_junit(out / "junit.xml", 0);
  const nlohmann::json summary = read_json_file(out / "summary.json");
  EXPECT_EQ(summary["counts"]["passed"], 3) << summary.dump(1);
  EXPECT_EQ(summary["exit_code"], 0);
  for (const SynthScan& s : kScans) {
    const nlohmann::json scan = scan_of(summary, s.id);
    EXPECT_EQ(scan["status"], "passed") << scan.dump(1);
    // Timing is reported beside the baseline's.
    EXPECT_GT(scan["measures"]["wall_s"].get<double>(), 0);
    EXPECT_GT(scan["measures"]["baseline_wall_s"].get<double>(), 0);
  }
  EXPECT_NE(read_text(out / "summary.html").find("skelseg regress: nothing regressed"), std::string::npos);
  EXPECT_EQ(file_bytes(committed_baseline() / "baseline.json"), before);  // compare never writes it
  // The stored set stays small.
  uintmax_t bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(committed_baseline()))
    if (e.is_regular_file()) bytes += e.file_size();
  EXPECT_LT(bytes, 2u << 20);
}

TEST_F(Regress, ChangedOptionIsRegressed) {
  ScratchDir out("regress_changed");
  // Cuts made at graph distance 2 instead of 3: the separated meshes change.
  nlohmann::json config = read_json_file(test_config());
  config["segment"] = {{"cut_threshold", 2}};
  write_text(out / "changed.json", config.dump());
  const std::string before = file_bytes(committed_baseline() / "baseline.json");
  const auto r = regress(committed_baseline(), out / "run", {"--config", (out / "changed.json").string()});
  ASSERT_EQ(r.exit_code, 1) << r.output;
  expect_well_formed_junit(out / "run/junit.xml", 3);
  const std::string junit = read_text(out / "run/junit.xml");
  EXPECT_NE(junit.find("<failure type=\"regression\" message=\"surface_mean_mm.new_to_baseline = "), std::string::npos)
      << junit;
  const nlohmann::json summary = read_json_file(out / "run/summary.json");
  EXPECT_EQ(summary["exit_code"], 1);
  EXPECT_EQ(summary["counts"]["regressed"], 3);
  // Every scan's surface moved; the vertex count moved past its threshold on most (since
  // the relative cost of assign_bones.h, cuts at distance 2 add few vertices to one scan).
  int vertex_count_failed = 0;
  for (const SynthScan& s : kScans) {
    const nlohmann::json failed = scan_of(summary, s.id)["failed"];
    EXPECT_NE(std::find(failed.begin(), failed.end(), "surface_mean_mm.new_to_baseline"), failed.end()) << failed;
    EXPECT_NE(std::find(failed.begin(), failed.end(), "bone_voxels"), failed.end()) << failed;
    vertex_count_failed += std::find(failed.begin(), failed.end(), "vertex_count_relative") != failed.end();
  }
  EXPECT_GE(vertex_count_failed, 2);
  EXPECT_NE(summary["warnings"].dump().find("the config differs"), std::string::npos);
  // Before/after renders for every regressed scan: 3 views x (baseline, new, distance).
  const std::string html = read_text(out / "run/summary.html");
  size_t images = 0;
  for (size_t at = html.find("data:image/png;base64,"); at != std::string::npos;
       at = html.find("data:image/png;base64,", at + 1))
    ++images;
  EXPECT_EQ(images, 27u);
  EXPECT_NE(html.find("skelseg regress: REGRESSED"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);  // self-contained
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(file_bytes(committed_baseline() / "baseline.json"), before);
}

TEST_F(Regress, PerturbedBaselineIsRegressedByTheRightMetrics) {
  ScratchDir out("regress_perturbed");
  const fs::path baseline = out / "baseline";
  fs::copy(committed_baseline(), baseline, fs::copy_options::recursive);
  // The humanoid's stored mesh lifted by 1 mm and one joint moved by (3, 0, 4) mm.
  const nlohmann::json record = read_json_file(baseline / "baseline.json");
  fs::path glb;
  for (const auto& s : record["scans"])
    if (s["id"] == "humanoid") glb = baseline / s["glb"].get<std::string>();
  Rig rig = read_glb_rig(glb);
  for (auto& p : rig.mesh.positions) p.y() += 0.001f;
  RigJoint& moved = rig.joints.back();
  moved.position += Eigen::Vector3d(0.003, 0, 0.004);
  write_gltf(rig, glb.string());

  const auto r = regress(baseline, out / "run");
  ASSERT_EQ(r.exit_code, 1) << r.output;
  const nlohmann::json summary = read_json_file(out / "run/summary.json");
  EXPECT_EQ(scan_of(summary, "quadruped")["status"], "passed");
  EXPECT_EQ(scan_of(summary, "humanoid_tilted")["status"], "passed");
  const nlohmann::json humanoid = scan_of(summary, "humanoid");
  EXPECT_EQ(humanoid["status"], "regressed");
  std::map<std::string, nlohmann::json> checks;
  for (const auto& c : humanoid["checks"]) checks[c["metric"]] = c;
  EXPECT_NEAR(checks["joint_position_mm"]["value"].get<double>(), 5.0, 1e-3);
  EXPECT_EQ(checks["joint_position_mm"]["detail"], moved.name);
  EXPECT_FALSE(checks["joint_position_mm"]["passed"].get<bool>());
  // A 1 mm lift: no vertex farther than 1 mm from the other surface, most of them moved.
  for (const char* m : {"surface_mean_mm.new_to_baseline", "surface_mean_mm.baseline_to_new"}) {
    EXPECT_FALSE(checks[m]["passed"].get<bool>()) << m;
    EXPECT_GT(checks[m]["value"].get<double>(), 0.2) << m;
    EXPECT_LE(checks[m]["value"].get<double>(), 1.0 + 0.031) << m;
  }
  // (The lifted mesh is written quantised again: a vertex may land one int16 step, 0.031
  // mm, off the exact lift.)
  EXPECT_LE(humanoid["measures"]["surface_max_mm"]["new_to_baseline"].get<double>(), 1.0 + 0.031);
  // What did not change passes: counts, bones, the new output's validity.
  for (const char* m : {"validity", "vertex_count_relative", "triangle_count_relative", "bone_voxels", "joint_names"})
    EXPECT_TRUE(checks[m]["passed"].get<bool>()) << m;
  const std::string junit = read_text(out / "run/junit.xml");
  EXPECT_NE(junit.find("joint_position_mm = 5 mm, limit &lt;= 0.5 mm: 4.5 mm beyond (10x the limit) [" + moved.name + "]"),
            std::string::npos)
      << junit;
}

TEST_F(Regress, BadInputExitsTwoNamingTheFileAndField) {
  ScratchDir out("regress_bad_input");
  write_text(out / "thresholds.json", R"({"surface_mean": 0.2})");
  auto r = regress(committed_baseline(), out / "a", {"--thresholds", (out / "thresholds.json").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("thresholds.json:/surface_mean: unknown field"), std::string::npos) << r.output;

  fs::create_directories(out / "empty_baseline");
  r = regress(out / "empty_baseline", out / "b");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("empty_baseline/baseline.json: no baseline here"), std::string::npos) << r.output;

  // One scan's annotations broken: that scan is an error, the others still run.
  const fs::path mixed = out / "mixed";
  fs::create_directories(mixed);
  fs::copy(datasets() / "quadruped", mixed / "quadruped", fs::copy_options::recursive);
  fs::copy(datasets() / "humanoid", mixed / "humanoid", fs::copy_options::recursive);
  write_text(mixed / "humanoid/annotations.json", R"({"format": "skelseg-annotations/1", "skeleton": 7})");
  r = run_skelseg({"regress", "--datasets", mixed.string(), "--baseline", committed_baseline().string(), "--out",
                   (out / "c").string(), "--config", test_config().string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  const nlohmann::json summary = read_json_file(out / "c/summary.json");
  EXPECT_EQ(scan_of(summary, "quadruped")["status"], "passed");
  const nlohmann::json bad = scan_of(summary, "humanoid");
  EXPECT_EQ(bad["status"], "bad_input");
  EXPECT_EQ(bad["error"]["file"], (mixed / "humanoid/annotations.json").string()) << bad.dump(1);
  EXPECT_NE(read_text(out / "c/junit.xml").find("<error type=\"bad_input\" message=\"" + (mixed / "humanoid/annotations.json").string()),
            std::string::npos);
  // The baseline holds humanoid_tilted, which is not among these datasets: said, not gated.
  EXPECT_NE(summary["warnings"].dump().find("humanoid_tilted"), std::string::npos);
}

TEST_F(Regress, UpdateWritesABaselineThatThenComparesClean) {
  ScratchDir out("regress_update");
  const fs::path baseline = out / "baseline";
  // No baseline yet: a compare run says so (exit 2); --update creates it.
  EXPECT_EQ(regress(baseline, out / "first").exit_code, 2);
  // The later runs share the first one's stage cache (--cache): their verdicts must not
  // depend on it, and they take a fraction of the time.
  fs::create_directories(out / "cache");
  const std::string cache = (out / "cache").string();
  const auto r = run_shell("SKELSEG_BASELINE_COMMIT=cafe123 " + testing::skelseg_binary().string() + " regress --datasets " +
                           datasets().string() + " --baseline " + baseline.string() + " --out " + (out / "u").string() +
                           " --config " + test_config().string() + " --update --cache " + cache);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json record = read_json_file(baseline / "baseline.json");
  EXPECT_EQ(record["format"], "skelseg-regress-baseline/1");
  EXPECT_EQ(record["commit"], "cafe123");
  EXPECT_EQ(record["commit_from"], "SKELSEG_BASELINE_COMMIT");
  EXPECT_EQ(record["skelseg_version"], SKELSEG_VERSION);
  EXPECT_EQ(record["config"], "config.json");
  ASSERT_EQ(record["scans"].size(), 3u);
  for (const auto& s : record["scans"]) {
    EXPECT_TRUE(fs::is_regular_file(baseline / s["glb"].get<std::string>())) << s;
    const nlohmann::json report = read_json_file(baseline / s["report"].get<std::string>());
    EXPECT_EQ(report["scan"]["path"], s["id"]);  // relative: the baseline is committed
  }
  const nlohmann::json updated = read_json_file(out / "u/summary.json");
  EXPECT_EQ(updated["counts"]["updated"], 3);
  // Nothing half-written is left beside it.
  for (const auto& e : fs::directory_iterator(out.path()))  // staging: .baseline.tmp-*
    EXPECT_EQ(e.path().filename().string().find(".baseline."), std::string::npos) << e.path();

  auto clean = regress(baseline, out / "compare", {"--cache", cache});
  EXPECT_EQ(clean.exit_code, 0) << clean.output;
  EXPECT_EQ(read_json_file(out / "compare/summary.json")["counts"]["passed"], 3);
  // A manifest naming a scan the baseline does not hold: no_baseline, exit 1.
  const fs::path listed = out / "listed";
  fs::create_directories(listed);
  write_text(listed / "datasets.json",
             nlohmann::json{{"format", "skelseg-regress-datasets/1"},
                            {"scans", {{{"scan", (datasets() / "quadruped").string()},
                                        {"annotations", (datasets() / "quadruped/annotations.json").string()}},
                                       {{"id", "extra"},
                                        {"scan", (datasets() / "humanoid").string()},
                                        {"annotations", (datasets() / "humanoid/annotations.json").string()}}}}}
                 .dump());
  const auto missing = run_skelseg({"regress", "--datasets", listed.string(), "--baseline", baseline.string(), "--out",
                                    (out / "listed_out").string(), "--config", test_config().string(), "--cache", cache});
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  const nlohmann::json listed_summary = read_json_file(out / "listed_out/summary.json");
  EXPECT_EQ(scan_of(listed_summary, "quadruped")["status"], "passed");
  EXPECT_EQ(scan_of(listed_summary, "extra")["status"], "no_baseline");
  EXPECT_NE(read_text(out / "listed_out/junit.xml").find("<failure type=\"no_baseline\" message=\"the baseline holds no entry"),
            std::string::npos);

  // A second update replaces it whole (the previous comparison still reported).
  ASSERT_EQ(regress(baseline, out / "u2", {"--update", "--cache", cache}).exit_code, 0);
  EXPECT_EQ(read_json_file(baseline / "baseline.json")["scans"].size(), 3u);
  EXPECT_EQ(read_json_file(out / "u2/summary.json")["baseline"]["commit"], "cafe123");
}

}  // namespace
}  // namespace skelseg
