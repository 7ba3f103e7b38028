// report.html in a real browser: headless Chromium opens the page from disk, logs no
// console message, finds every image decoded (the page's own check, which the broken
// case below proves can fail), and its screenshot is a real picture. Plus the page is
// self-contained (no external resource) and escapes what it prints.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <regex>

#include "skelseg/report/base64_encode.h"
#include "skelseg/io/encode_png.h"
#include "skelseg/io/read_image_file.h"
#include "skelseg/report/report_html.h"
#include "support/testing.h"

namespace {

using namespace skelseg;
using skelseg::testing::read_text;
using skelseg::testing::run_shell;
using skelseg::testing::ScratchDir;
using skelseg::testing::write_text;
namespace fs = std::filesystem;

std::string png_of_circle(int size, cv::Scalar colour) {
  cv::Mat image(size, size, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::circle(image, {size / 2, size / 2}, size / 3, colour, cv::FILLED);
  return skelseg::encode_png(image);
}

nlohmann::json sample_report() {
  return nlohmann::json::parse(R"({
    "format": "skelseg-report/1", "name": "bear <blue> & co", "skelseg_version": "0.1.0",
    "pipeline": "scan_to_rig", "scan": {"path": "scans/bear", "frames": 24}, "wall_s": 1.25,
    "outputs": {"glb": "bear.glb", "html": "report.html"},
    "ground": {"plane_world": [0, 1, 0, 0.1], "rms_mm": 0.4},
    "nodes": {"pelvis": {"position_model": [0, 0.05, 0], "radius": 0.03, "radius_from": "given",
                         "position_from": "clicks", "reprojection_px": [0.5, 0.7]}},
    "mesh": {"vertices": 100, "triangles": 196, "parts": 1, "watertight": true},
    "stages": [{"name": "fuse", "item": null, "wall_s": 0.2, "cache": "miss", "why": "new", "counts": {"frames": 24}},
               {"name": "distance", "item": "pelvis->spine", "wall_s": 0.01, "cache": "hit"}]})");
}

TEST(Base64, KnownVectors) {
  EXPECT_EQ(base64_encode(""), "");
  EXPECT_EQ(base64_encode("f"), "Zg==");
  EXPECT_EQ(base64_encode("fo"), "Zm8=");
  EXPECT_EQ(base64_encode("foo"), "Zm9v");
  EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64_encode(std::string("\xff\x00\x10", 3)), "/wAQ");
}

TEST(ReportHtml, SelfContainedAndEscaped) {
  const std::string html = report_html(sample_report(), {{"Mesh", "", {{"front", "by bone", png_of_circle(64, {0, 0, 255})}}}});
  EXPECT_NE(html.find("bear &lt;blue&gt; &amp; co"), std::string::npos);
  EXPECT_EQ(html.find("bear <blue>"), std::string::npos);
  // Nothing fetched from elsewhere: every src is a data: URI.
  const std::regex src("src=\"([^\"]*)\"");
  int images = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), src); it != std::sregex_iterator(); ++it, ++images)
    EXPECT_EQ((*it)[1].str().rfind("data:image/png;base64,", 0), 0u);
  EXPECT_EQ(images, 1);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_NE(html.find("pelvis-&gt;spine"), std::string::npos);  // the stage table
}

struct BrowserResult {
  std::string dom;
  std::string log;
  int exit_code = -1;
};

BrowserResult open_in_chromium(const fs::path& page, const fs::path& work, const std::string& extra) {
  const std::string flags =
      "--headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking "
      "--disable-component-update --disable-sync --enable-logging=stderr --v=0 --user-data-dir=" +
      (work / "profile").string();
  BrowserResult r;
  auto run = run_shell("timeout 120 chromium " + flags + " " + extra + " file://" + page.string() + " > " +
                       (work / "dom.html").string() + " 2> " + (work / "log.txt").string());
  r.exit_code = run.exit_code;
  r.dom = fs::exists(work / "dom.html") ? read_text(work / "dom.html") : "";
  r.log = fs::exists(work / "log.txt") ? read_text(work / "log.txt") : "";
  return r;
}

bool have_chromium() { return run_shell("command -v chromium >/dev/null 2>&1").exit_code == 0; }

TEST(ReportHtml, ChromiumDecodesEveryImageAndLogsNothing) {
  if (!have_chromium()) GTEST_SKIP() << "chromium is not installed (scripts/install_deps.sh installs it)";
  ScratchDir dir("report-html");
  std::vector<ReportSection> sections = {
      {"Mesh coloured by bone", "three views", {{"front", "", png_of_circle(200, {0, 0, 255})},
                                                {"side", "", png_of_circle(200, {0, 255, 0})},
                                                {"top", "", png_of_circle(200, {255, 0, 0})}}},
      {"Test poses", "", {{"arms raised", "", png_of_circle(120, {0, 128, 255})}}}};
  write_text(dir / "report.html", report_html(sample_report(), sections));
  const BrowserResult dom = open_in_chromium(dir / "report.html", dir.path(), "--dump-dom");
  ASSERT_EQ(dom.exit_code, 0) << dom.log;
  EXPECT_NE(dom.dom.find("data-images=\"ok 4\""), std::string::npos) << dom.dom.substr(0, 400);
  EXPECT_EQ(dom.log.find(":CONSOLE"), std::string::npos) << dom.log;

  const fs::path shot = dir / "shot.png";
  const BrowserResult s =
      open_in_chromium(dir / "report.html", dir.path(), "--window-size=1280,1600 --screenshot=" + shot.string());
  ASSERT_EQ(s.exit_code, 0) << s.log;
  cv::Mat image = skelseg::read_image_file(shot);  // B,G,R(,A)
  ASSERT_FALSE(image.empty()) << s.log;
  if (image.channels() == 4) cv::cvtColor(image, image, cv::COLOR_BGRA2BGR);
  ASSERT_EQ(image.type(), CV_8UC3);
  // The three circles are drawn: red, green and blue pixels all appear.
  cv::Mat channels[3];
  cv::split(image, channels);
  auto count = [&](int c) {
    cv::Mat mask = (channels[c] > 200) & (channels[(c + 1) % 3] < 60) & (channels[(c + 2) % 3] < 60);
    return cv::countNonZero(mask);
  };
  EXPECT_GT(count(0), 1000);  // blue
  EXPECT_GT(count(1), 1000);  // green
  EXPECT_GT(count(2), 1000);  // red
}

TEST(ReportHtml, ABrokenImageIsCaught) {
  if (!have_chromium()) GTEST_SKIP() << "chromium is not installed (scripts/install_deps.sh installs it)";
  ScratchDir dir("report-html-broken");
  write_text(dir / "report.html",
             report_html(sample_report(), {{"Mesh", "", {{"front", "", png_of_circle(64, {0, 0, 255})},
                                                         {"bad", "", std::string("not a png at all")}}}}));
  const BrowserResult dom = open_in_chromium(dir / "report.html", dir.path(), "--dump-dom");
  ASSERT_EQ(dom.exit_code, 0) << dom.log;
  EXPECT_NE(dom.dom.find("data-images=\"broken 1\""), std::string::npos) << dom.dom.substr(0, 400);
}

}  // namespace
