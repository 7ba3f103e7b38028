// The annotate page in a real browser (issue 25 item 5): headless Chromium driven over
// the DevTools protocol by tools/annotate_browser/annotate_page.mjs opens the page on a
// synthetic scan served by `skelseg annotate` (in process), clicks the generator's
// ground points and every node's projections in the frames the generator used, types
// each node's radius, saves, runs, then makes a bad click and undoes it. Judged here:
// the saved file equals the generator's annotations within 0.5 px (radii exactly);
// `skelseg run` on it gives the report the generator's file gives (nodes within 0.5 mm,
// every bone's voxels within 1%); the live run's report shows its images; the bad click
// is flagged and undone; the page logged nothing. Screenshots of each step go to
// BUILD/test-artifacts/annotate_page/ for a person to look at.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "skelseg/annotate/run_annotate_server.h"
#include "support/annotate_server_thread.h"
#include "support/small_synth_scan.h"
#include "support/testing.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using skelseg::testing::read_text;
using skelseg::testing::run_shell;
using skelseg::testing::run_skelseg;
using skelseg::testing::ScratchDir;

std::string browser_missing() {
  if (run_shell("command -v chromium >/dev/null 2>&1").exit_code != 0)
    return "chromium is not installed (scripts/install_deps.sh installs it)";
  if (run_shell("command -v node >/dev/null 2>&1").exit_code != 0) return "node is not installed (scripts/install_deps.sh)";
  if (!fs::exists(skelseg::testing::repo_dir() / "tools/annotate_browser/node_modules/chrome-remote-interface/package.json"))
    return "chrome-remote-interface is not installed (tools/annotate_browser/install.sh; scripts/install_deps.sh runs it)";
  return "";
}

// Clicks of one list equal within tol px, in the same frames and order.
void expect_same_clicks(const json& got, const json& want, const std::string& what, double tol = 0.5) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(got[i]["frame"], want[i]["frame"]) << what << " click " << i;
    const double dx = got[i]["pixel"][0].get<double>() - want[i]["pixel"][0].get<double>(),
                 dy = got[i]["pixel"][1].get<double>() - want[i]["pixel"][1].get<double>();
    EXPECT_LE(std::hypot(dx, dy), tol) << what << " click " << i;
  }
}

TEST(AnnotatePage, APersonsClicksInChromiumGiveTheGeneratorsAnnotations) {
  if (const std::string missing = browser_missing(); !missing.empty()) GTEST_SKIP() << missing;
  ScratchDir dir("annotate-page");
  const skelseg::SynthResult synth = skelseg::testing::small_synth_scan(dir / "scan");
  const fs::path generated_file = dir / "generated.json";
  fs::rename(synth.annotations, generated_file);  // the page starts from nothing
  const json generated = json::parse(read_text(generated_file));

  skelseg::AnnotateServerOptions o;
  o.settings.scan = synth.scan_dir;
  o.settings.out = dir / "live";
  const skelseg::testing::AnnotateServerThread server(o);
  const int port = server.port();

  const fs::path shots = fs::path(SKELSEG_BUILD_DIR) / "test-artifacts" / "annotate_page";
  fs::remove_all(shots);
  fs::create_directories(shots);
  const auto run = run_shell("timeout 600 node '" + (skelseg::testing::repo_dir() / "tools/annotate_browser/annotate_page.mjs").string() +
                             "' http://127.0.0.1:" + std::to_string(port) + "/ '" + generated_file.string() + "' '" +
                             shots.string() + "' 2> '" + (dir / "node.log").string() + "'");
  const json result = json::parse(run.output.substr(run.output.rfind("{\"steps\"") == std::string::npos ? 0 : run.output.rfind("{\"steps\"")),
                                  nullptr, false);
  ASSERT_EQ(run.exit_code, 0) << run.output << read_text(dir / "node.log");
  ASSERT_TRUE(result.is_object()) << run.output;
  EXPECT_TRUE(result["console"].empty()) << result["console"].dump();
  std::printf("page opened in %d ms; the live run's report shown %d ms after Run; screenshots in %s\n",
              result["open_ms"].get<int>(), result["run_ms"].get<int>(), shots.c_str());
  std::map<std::string, json> steps;
  for (const auto& s : result["steps"]) steps[s["step"]] = s;
  EXPECT_NE(steps["ground"]["info"].get<std::string>().find(std::to_string(generated["ground"]["clicks"].size()) + " clicks"),
            std::string::npos) << steps["ground"].dump();

  // Saved: the generator's annotations, within half a pixel.
  ASSERT_EQ(steps["save"]["message"].get<std::string>().rfind("saved", 0), 0u) << steps["save"].dump();
  const fs::path saved_file = synth.scan_dir / "annotations.json";
  const json saved = json::parse(read_text(saved_file));
  EXPECT_EQ(saved["format"], generated["format"]);
  EXPECT_EQ(saved["skeleton"]["template"], generated["skeleton"]["template"]);
  expect_same_clicks(saved["ground"]["clicks"], generated["ground"]["clicks"], "ground");
  ASSERT_EQ(saved["skeleton"]["nodes"].size(), generated["skeleton"]["nodes"].size());
  for (const auto& [name, node] : generated["skeleton"]["nodes"].items()) {
    const json& got = saved["skeleton"]["nodes"][name];
    expect_same_clicks(got["clicks"], node["clicks"], name);
    EXPECT_NEAR(got["radius"].get<double>(), node["radius"].get<double>(), 1e-12) << name;
  }

  // skelseg run on the saved file gives the generator's file's report.
  auto report_of = [&](const fs::path& annotations, const std::string& out) {
    const auto r = run_skelseg({"run", "--scan", synth.scan_dir.string(), "--annotations", annotations.string(), "--out",
                                (dir / out).string()});
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return json::parse(read_text(dir / out / "report.json"));
  };
  const json mine = report_of(saved_file, "from-page"), theirs = report_of(generated_file, "from-generator");
  for (const auto& [name, node] : theirs["nodes"].items())
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(mine["nodes"][name]["position_world"][k].get<double>(), node["position_world"][k].get<double>(), 0.0005) << name;
  const json& a = mine["segmentation"]["voxels_per_bone"];
  const json& b = theirs["segmentation"]["voxels_per_bone"];
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < b.size(); ++i)
    EXPECT_LE(std::abs(a[i].get<double>() - b[i].get<double>()), 0.01 * b[i].get<double>() + 2) << "bone " << i;

  // The live run showed its report, images decoded.
  EXPECT_EQ(steps["run"]["status"].get<std::string>().rfind("run ", 0), 0u) << steps["run"].dump();
  EXPECT_EQ(steps["run"]["images"].get<std::string>().rfind("ok ", 0), 0u) << steps["run"].dump();
  // The bad click is flagged next to its node, and undo takes it back.
  EXPECT_NE(steps["bad_click"]["info"].get<std::string>().find("a click disagrees"), std::string::npos) << steps["bad_click"].dump();
  EXPECT_EQ(steps["undo"]["info"].get<std::string>().find("disagrees"), std::string::npos) << steps["undo"].dump();
  EXPECT_NE(steps["undo"]["info"].get<std::string>().find("2 frames"), std::string::npos) << steps["undo"].dump();
  EXPECT_GE(result["screenshots"].size(), 6u);
  for (const auto& s : result["screenshots"]) EXPECT_GT(fs::file_size(s.get<std::string>()), 1000u) << s;
}

}  // namespace
