#include "skelseg/io/read_scan.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>

#include "skelseg/core/error.h"
#include "skelseg/io/write_png_file.h"
#include "skelseg/io/load_frame.h"
#include "support/testing.h"

using nlohmann::json;
using skelseg::InputError;
using skelseg::load_color;
using skelseg::load_depth;
using skelseg::read_scan;
using skelseg::Scan;
using skelseg::testing::ScratchDir;
using skelseg::testing::write_text;
namespace fs = std::filesystem;

namespace {

using skelseg::testing::error_of;

void write_png(const fs::path& path, const cv::Mat& image) {
  fs::create_directories(path.parent_path());
  skelseg::write_png_file(path, image);
}

// A depth image whose value encodes its pixel, so that "exactly as stored" is checkable.
cv::Mat depth_pattern(int width, int height) {
  cv::Mat m(height, width, CV_16UC1);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) m.at<uint16_t>(y, x) = static_cast<uint16_t>(1000 + 100 * y + x);
  return m;
}

const json kIdentity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

// A skelseg-scan/1 folder with two 8x6 frames; frame 1 has no colour.
class SkelsegScan : public ::testing::Test {
 protected:
  ScratchDir dir{"read_scan"};
  fs::path folder = dir / "bear_blue";
  json doc;

  void SetUp() override {
    write_png(folder / "depth/000000.png", depth_pattern(8, 6));
    write_png(folder / "depth/000001.png", depth_pattern(8, 6));
    cv::Mat bgr(6, 8, CV_8UC3, cv::Scalar(10, 20, 30));  // B=10 G=20 R=30
    write_png(folder / "color/000000.png", bgr);
    json k = {{"width", 8}, {"height", 6}, {"fx", 7.0}, {"fy", 7.5}, {"cx", 3.5}, {"cy", 2.5}};
    doc = {{"format", "skelseg-scan/1"},
           {"name", "bear"},
           {"depth_scale", 1000.0},
           {"depth_intrinsics", k},
           {"frames",
            {{{"depth", "depth/000000.png"}, {"color", "color/000000.png"},
              {"camera_to_world", kIdentity}, {"time", 0.0}},
             {{"depth", "depth/000001.png"},
              {"camera_to_world", {0, -1, 0, 0.5, 1, 0, 0, 0, 0, 0, 1, 0.25, 0, 0, 0, 1}},
              {"time", 0.5}}}}};
  }
  Scan read() {
    write_text(folder / "scan.json", doc.dump(2));
    return read_scan(folder);
  }
  void expect_error(const std::string& pointer, const std::string& what) {
    std::string e = error_of([&] { read(); });
    EXPECT_NE(e.find("scan.json:" + pointer + ":"), std::string::npos) << e;
    EXPECT_NE(e.find(what), std::string::npos) << e;
  }
};

}  // namespace

TEST_F(SkelsegScan, ReadsEveryField) {
  Scan s = read();
  EXPECT_EQ(s.format, "skelseg-scan/1");
  EXPECT_EQ(s.name, "bear");
  EXPECT_EQ(s.depth_scale, 1000.0);
  EXPECT_EQ(s.depth_intrinsics.width, 8);
  EXPECT_EQ(s.depth_intrinsics.fy, 7.5);
  EXPECT_EQ(s.depth_intrinsics.cy, 2.5);
  EXPECT_FALSE(s.depth_intrinsics.has_distortion());
  EXPECT_EQ(s.color_intrinsics.fx, 7.0);  // defaults to the depth camera
  ASSERT_EQ(s.frames.size(), 2u);
  EXPECT_TRUE(s.frames[0].depth.is_absolute());
  EXPECT_EQ(s.frames[0].depth, fs::absolute(folder / "depth/000000.png").lexically_normal());
  EXPECT_EQ(s.frames[0].color, fs::absolute(folder / "color/000000.png").lexically_normal());
  EXPECT_TRUE(s.frames[1].color.empty());
  EXPECT_EQ(s.frames[1].time, 0.5);
  EXPECT_TRUE(s.frames[1].camera_to_world.isApprox(
      Eigen::Isometry3d(Eigen::Translation3d(0.5, 0, 0.25) *
                        Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()))));
  EXPECT_NE(s.frames[1].source.find("scan.json:/frames/1"), std::string::npos);
  EXPECT_FALSE(s.volume);
  EXPECT_TRUE(s.depth_to_color.isApprox(Eigen::Isometry3d::Identity()));

  doc.erase("name");  // optional: the folder's name
  doc["color_intrinsics"] = {{"width", 16}, {"height", 12}, {"fx", 14.0}, {"fy", 14.0},
                             {"cx", 7.5},   {"cy", 5.5},    {"distortion", {0.1, -0.2, 0.001, 0.002}}};
  doc["depth_to_color"] = {1, 0, 0, 0.025, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  doc["volume"] = {{"origin", {-0.125, -0.125, -0.02}}, {"size", 0.25}, {"resolution", 64}};
  s = read();
  EXPECT_EQ(s.name, "bear_blue");
  EXPECT_EQ(s.color_intrinsics.width, 16);
  EXPECT_EQ(s.color_intrinsics.distortion, (std::vector<double>{0.1, -0.2, 0.001, 0.002, 0.0}));
  EXPECT_NEAR(s.depth_to_color.translation().x(), 0.025, 1e-15);
  ASSERT_TRUE(s.volume);
  EXPECT_EQ(s.volume->origin, Eigen::Vector3d(-0.125, -0.125, -0.02));
  EXPECT_EQ(s.volume->size, 0.25);
  EXPECT_EQ(s.volume->resolution, 64);
  // The scan.json path itself is accepted too.
  EXPECT_EQ(read_scan(folder / "scan.json").frames.size(), 2u);
}

TEST_F(SkelsegScan, LoadsImagesAsStored) {
  Scan s = read();
  cv::Mat d = load_depth(s, 1);
  ASSERT_EQ(d.type(), CV_16UC1);
  EXPECT_EQ(d.cols, 8);
  EXPECT_EQ(d.rows, 6);
  EXPECT_EQ(cv::norm(d, depth_pattern(8, 6), cv::NORM_INF), 0.0);

  cv::Mat c = load_color(s, 0);
  ASSERT_EQ(c.type(), CV_8UC3);
  EXPECT_EQ(c.at<cv::Vec3b>(2, 3), cv::Vec3b(30, 20, 10));  // RGB order
  EXPECT_TRUE(load_color(s, 1).empty());                   // frame without colour

  write_png(folder / "color/000000.png", cv::Mat(6, 8, CV_8UC1, cv::Scalar(77)));
  c = load_color(s, 0);
  ASSERT_EQ(c.type(), CV_8UC3);
  EXPECT_EQ(c.at<cv::Vec3b>(0, 0), cv::Vec3b(77, 77, 77));
  write_png(folder / "color/000000.png", cv::Mat(6, 8, CV_8UC4, cv::Scalar(1, 2, 3, 255)));
  c = load_color(s, 0);
  ASSERT_EQ(c.type(), CV_8UC3);
  EXPECT_EQ(c.at<cv::Vec3b>(5, 7), cv::Vec3b(3, 2, 1));

  write_png(folder / "color/000000.png", cv::Mat(5, 8, CV_8UC3, cv::Scalar(0)));
  std::string e = error_of([&] { load_color(s, 0); });
  EXPECT_NE(e.find("000000.png:frame 0: expected 8x6 pixels (color_intrinsics), got 8x5"),
            std::string::npos) << e;

  EXPECT_THROW(load_depth(s, 2), skelseg::InternalError);
}

TEST_F(SkelsegScan, BadDepthImages) {
  Scan s = read();
  write_png(folder / "depth/000001.png", cv::Mat(6, 8, CV_8UC3, cv::Scalar(1, 2, 3)));
  std::string e = error_of([&] { load_depth(s, 1); });
  EXPECT_NE(e.find("depth/000001.png:frame 1: expected a 16-bit single-channel PNG, got 8-bit 3-channel"),
            std::string::npos) << e;

  write_png(folder / "depth/000001.png", cv::Mat(6, 8, CV_8UC1, cv::Scalar(1)));
  e = error_of([&] { load_depth(s, 1); });
  EXPECT_NE(e.find("got 8-bit 1-channel"), std::string::npos) << e;

  write_png(folder / "depth/000001.png", depth_pattern(4, 3));
  e = error_of([&] { load_depth(s, 1); });
  EXPECT_NE(e.find("depth/000001.png:frame 1: expected 8x6 pixels (depth_intrinsics), got 4x3"),
            std::string::npos) << e;

  write_text(folder / "depth/000001.png", "not a png");
  e = error_of([&] { load_depth(s, 1); });
  EXPECT_NE(e.find("depth/000001.png:frame 1: cannot be decoded"), std::string::npos) << e;

  fs::remove(folder / "depth/000001.png");
  e = error_of([&] { load_depth(s, 1); });
  EXPECT_NE(e.find("depth/000001.png:frame 1: the image file does not exist"), std::string::npos) << e;
}

TEST_F(SkelsegScan, MissingFrameFiles) {
  doc["frames"][1]["depth"] = "depth/000007.png";
  expect_error("/frames/1/depth", "000007.png does not exist");
  doc["frames"][1]["depth"] = "depth/000001.png";
  doc["frames"][0]["color"] = "color/missing.jpg";
  expect_error("/frames/0/color", "missing.jpg does not exist");
}

TEST_F(SkelsegScan, FieldErrors) {
  json good = doc;
  doc["format"] = "skelseg-scan/2";
  expect_error("/format", "unknown format \"skelseg-scan/2\"");
  doc = good;
  doc.erase("format");
  expect_error("/format", "required field is missing");

  doc = good;
  doc["frames"][0]["camera_to_world"] = {1, 0, 0, 0, 0, 1.1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  expect_error("/frames/0/camera_to_world", "not orthonormal");
  doc = good;
  doc["depth_to_color"] = {1, 0.2, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  expect_error("/depth_to_color", "not orthonormal");

  doc = good;
  doc["depth_scale"] = 0;
  expect_error("/depth_scale", "expected a positive number, got 0");
  doc = good;
  doc["depth_intrinsics"]["fx"] = "570";
  expect_error("/depth_intrinsics/fx", "got the string \"570\"");
  doc = good;
  doc["depth_intrinsics"]["width"] = 640.5;
  expect_error("/depth_intrinsics/width", "whole number");
  doc = good;
  doc["depth_intrinsics"]["height"] = 0;
  expect_error("/depth_intrinsics/height", "whole number from 1");
  doc = good;
  doc["depth_intrinsics"]["distortion"] = {0.1, 0.2, 0.3};
  expect_error("/depth_intrinsics/distortion", "expected 5 numbers");
  doc = good;
  doc["volume"] = {{"origin", {0, 0, 0}}, {"size", 0.25}, {"resolution", 4}};
  expect_error("/volume/resolution", "from 8 to 2048");
  doc = good;
  doc["volume"] = {{"origin", {0, 0}}, {"size", 0.25}, {"resolution", 128}};
  expect_error("/volume/origin", "array of 3 numbers");
  doc = good;
  doc["frames"] = json::array();
  expect_error("/frames", "no frames");
  doc = good;
  doc["frames"][1].erase("camera_to_world");
  expect_error("/frames/1/camera_to_world", "required field is missing");

  // Unknown fields, at every level: a typo never falls back to a default.
  doc = good;
  doc["volum"] = {{"origin", {0, 0, 0}}, {"size", 0.25}, {"resolution", 128}};
  expect_error("/volum", "unknown field \"volum\"");
  doc = good;
  doc["frames"][0]["pose"] = kIdentity;
  expect_error("/frames/0/pose", "unknown field \"pose\"");
  doc = good;
  doc["depth_intrinsics"]["k1"] = 0.1;
  expect_error("/depth_intrinsics/k1", "unknown field");

  // A number too large for a double: named by file and line.
  doc = good;
  std::string text = doc.dump(2);
  size_t at = text.find("1000.0");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 6, "1e999");
  write_text(folder / "scan.json", text);
  std::string e = error_of([&] { read_scan(folder); });
  int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
  EXPECT_NE(e.find("scan.json:line " + std::to_string(line) + ": not valid JSON"), std::string::npos) << e;
}

TEST(ReadScan, NotAScan) {
  ScratchDir dir("read_scan_none");
  std::string e = error_of([&] { read_scan(dir.path()); });
  EXPECT_NE(e.find("not a scan folder"), std::string::npos) << e;
  e = error_of([&] { read_scan(dir / "nothing"); });
  EXPECT_NE(e.find("nothing: the scan does not exist"), std::string::npos) << e;
}

// ---------------------------------------------------------------- TUM RGB-D

namespace {

// Depth frames at 1.0, 1.1 and 1.2 s; poses near 1.0 and 1.1 only; rgb near 1.0 only.
struct TumFolder {
  ScratchDir dir{"read_scan_tum"};
  fs::path root = dir / "rgbd_dataset_freiburg1_xyz";
  std::string groundtruth =
      "# ground truth trajectory\n"
      "# timestamp tx ty tz qx qy qz qw\n"
      "0.995 0.1 0.2 0.3 0 0 0.7071067811865476 0.7071067811865476\n"
      "1.105 1.0 2.0 3.0 0 0 0 1\n";

  TumFolder() {
    cv::Mat depth = cv::Mat::zeros(480, 640, CV_16UC1);
    for (const char* name : {"depth/1.000000.png", "depth/1.100000.png", "depth/1.200000.png"})
      write_png(root / name, depth);
    write_png(root / "rgb/1.010000.png", cv::Mat(480, 640, CV_8UC3, cv::Scalar(0, 0, 0)));
    write_png(root / "rgb/1.190000.png", cv::Mat(480, 640, CV_8UC3, cv::Scalar(0, 0, 0)));
    write_text(root / "depth.txt",
               "# depth maps\n# file: 'x.bag'\n# timestamp filename\n"
               "1.000000 depth/1.000000.png\n1.100000 depth/1.100000.png\n"
               "1.200000 depth/1.200000.png\n");
    write_text(root / "rgb.txt", "# color images\n1.010000 rgb/1.010000.png\n1.190000 rgb/1.190000.png\n");
    write_text(root / "groundtruth.txt", groundtruth);
  }
};

}  // namespace

TEST(ReadScanTum, AssociatesByTimestamp) {
  TumFolder tum;
  Scan s = read_scan(tum.root);
  EXPECT_EQ(s.format, "tum-rgbd");
  EXPECT_EQ(s.name, "rgbd_dataset_freiburg1_xyz");
  EXPECT_EQ(s.depth_scale, 5000.0);
  EXPECT_EQ(s.depth_intrinsics.width, 640);
  EXPECT_EQ(s.depth_intrinsics.height, 480);
  EXPECT_EQ(s.depth_intrinsics.fx, 525.0);
  EXPECT_EQ(s.depth_intrinsics.fy, 525.0);
  EXPECT_EQ(s.depth_intrinsics.cx, 319.5);
  EXPECT_EQ(s.depth_intrinsics.cy, 239.5);
  // 1.2 has no pose within 0.02 s (nearest 1.105): dropped.
  ASSERT_EQ(s.frames.size(), 2u);
  EXPECT_EQ(s.frames[0].time, 1.0);
  EXPECT_EQ(s.frames[1].time, 1.1);
  EXPECT_EQ(s.frames[0].depth, tum.root / "depth/1.000000.png");
  EXPECT_EQ(s.frames[0].color, tum.root / "rgb/1.010000.png");  // 0.01 s away
  EXPECT_TRUE(s.frames[1].color.empty());                       // nearest rgb 0.09 s away
  Eigen::Isometry3d expected = Eigen::Translation3d(0.1, 0.2, 0.3) *
                               Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());
  EXPECT_TRUE(s.frames[0].camera_to_world.isApprox(expected, 1e-12));
  EXPECT_TRUE(s.frames[1].camera_to_world.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_EQ(load_depth(s, 1).type(), CV_16UC1);

  // A wider tolerance keeps the third frame (1.2 - 1.105 = 0.095 s) and gives frame 1 an rgb.
  skelseg::ReadScanOptions wide;
  wide.tum_max_time_difference = 0.1;
  s = read_scan(tum.root, wide);
  ASSERT_EQ(s.frames.size(), 3u);
  EXPECT_FALSE(s.frames[1].color.empty());

  // Too tight: nothing left is an error naming depth.txt.
  skelseg::ReadScanOptions tight;
  tight.tum_max_time_difference = 0.001;
  std::string e = error_of([&] { read_scan(tum.root, tight); });
  EXPECT_NE(e.find("depth.txt: none of the 3 depth frames has a pose"), std::string::npos) << e;
}

TEST(ReadScanTum, IntrinsicsFile) {
  TumFolder tum;
  write_text(tum.root / "intrinsics.K.txt", "517.3 0 318.6\n0 516.5 255.3\n0 0 1\n");
  Scan s = read_scan(tum.root);
  EXPECT_EQ(s.depth_intrinsics.fx, 517.3);
  EXPECT_EQ(s.depth_intrinsics.fy, 516.5);
  EXPECT_EQ(s.depth_intrinsics.cx, 318.6);
  EXPECT_EQ(s.depth_intrinsics.cy, 255.3);
  EXPECT_EQ(s.color_intrinsics.fx, 517.3);
}

TEST(ReadScanTum, Errors) {
  {
    TumFolder tum;
    write_text(tum.root / "groundtruth.txt", tum.groundtruth + "1.2 0 0 0 0 0 0.5 0.5\n");
    std::string e = error_of([&] { read_scan(tum.root); });
    EXPECT_NE(e.find("groundtruth.txt:line 5: the quaternion qx qy qz qw is not unit-norm"),
              std::string::npos) << e;
  }
  {
    TumFolder tum;
    write_text(tum.root / "groundtruth.txt", tum.groundtruth + "1.2 0 0 zero 0 0 0 1\n");
    std::string e = error_of([&] { read_scan(tum.root); });
    EXPECT_NE(e.find("groundtruth.txt:line 5: expected a number, got \"zero\""), std::string::npos) << e;
  }
  {
    TumFolder tum;
    write_text(tum.root / "groundtruth.txt", tum.groundtruth + "1.2 0 0 0 0 0 1\n");
    std::string e = error_of([&] { read_scan(tum.root); });
    EXPECT_NE(e.find("groundtruth.txt:line 5: expected 8 fields, got 7"), std::string::npos) << e;
  }
  {
    TumFolder tum;
    fs::remove(tum.root / "depth/1.100000.png");
    std::string e = error_of([&] { read_scan(tum.root); });
    EXPECT_NE(e.find("depth.txt:line 5: the depth image"), std::string::npos) << e;
    EXPECT_NE(e.find("1.100000.png does not exist"), std::string::npos) << e;
  }
  {
    TumFolder tum;
    fs::remove(tum.root / "groundtruth.txt");
    std::string e = error_of([&] { read_scan(tum.root); });
    EXPECT_NE(e.find("groundtruth.txt: file does not exist"), std::string::npos) << e;
  }
}

// ---------------------------------------------------------------- 7-Scenes / 3DMatch

TEST(ReadScanSevenScenes, SyntheticFolderAndErrors) {
  ScratchDir dir("read_scan_7scenes");
  fs::path root = dir / "seq-01";
  for (int i : {0, 2, 10}) {
    char stem[32];
    std::snprintf(stem, sizeof stem, "frame-%06d", i);
    write_png(root / (std::string(stem) + ".depth.png"), depth_pattern(8, 6));
    write_text(root / (std::string(stem) + ".pose.txt"),
               "1 0 0 " + std::to_string(i) + "\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
    if (i != 2) write_png(root / (std::string(stem) + ".color.png"), cv::Mat(6, 8, CV_8UC3));
  }
  std::string e = error_of([&] { read_scan(root); });
  EXPECT_NE(e.find("needs camera-intrinsics.txt or intrinsics.K.txt"), std::string::npos) << e;

  write_text(root / "camera-intrinsics.txt", "585 0 320\n0 585 240\n0 0 1\n");
  Scan s = read_scan(root);
  EXPECT_EQ(s.format, "7scenes");
  EXPECT_EQ(s.name, "seq-01");
  EXPECT_EQ(s.depth_scale, 1000.0);
  EXPECT_EQ(s.depth_intrinsics.width, 8);
  EXPECT_EQ(s.depth_intrinsics.height, 6);
  EXPECT_EQ(s.depth_intrinsics.fx, 585.0);
  ASSERT_EQ(s.frames.size(), 3u);
  // Sorted by frame number, not by name order of the directory listing.
  EXPECT_EQ(s.frames[2].depth.filename(), "frame-000010.depth.png");
  EXPECT_EQ(s.frames[2].camera_to_world.translation().x(), 10.0);
  EXPECT_TRUE(s.frames[1].color.empty());

  write_text(root / "frame-000002.pose.txt", "1 0 0 0\n0 1.01 0 0\n0 0 1 0\n0 0 0 1\n");
  e = error_of([&] { read_scan(root); });
  EXPECT_NE(e.find("frame-000002.pose.txt: the rotation is not orthonormal"), std::string::npos) << e;

  write_text(root / "frame-000002.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n");
  e = error_of([&] { read_scan(root); });
  EXPECT_NE(e.find("frame-000002.pose.txt: expected a 4x4 camera-to-world matrix (16 numbers), got 12"),
            std::string::npos) << e;

  write_text(root / "frame-000002.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 -inf\n");
  e = error_of([&] { read_scan(root); });
  EXPECT_NE(e.find("frame-000002.pose.txt:line 4: expected a finite number"), std::string::npos) << e;

  fs::remove(root / "frame-000002.pose.txt");
  e = error_of([&] { read_scan(root); });
  EXPECT_NE(e.find("frame-000002.pose.txt: file does not exist"), std::string::npos) << e;
  write_text(root / "frame-000002.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  ASSERT_EQ(read_scan(root).frames.size(), 3u);

  // Names that only look like frames are not frames; two names for one number, or a
  // number too long for an integer, are errors naming the file.
  for (const char* other : {"frame-.depth.png", "frame-12a.depth.png", "frame-000003.depth.png.bak", "xframe-4.depth.png"})
    write_text(root / other, "not a frame");
  EXPECT_EQ(read_scan(root).frames.size(), 3u);
  fs::copy_file(root / "frame-000010.depth.png", root / "frame-10.depth.png");
  e = error_of([&] { read_scan(root); });
  EXPECT_NE(e.find("frame number 10 is also frame-"), std::string::npos) << e;
  fs::remove(root / "frame-10.depth.png");
  // Zero padding of any length is still frame 10.
  fs::rename(root / "frame-000010.depth.png", root / "frame-0000000000000000000000010.depth.png");
  fs::rename(root / "frame-000010.pose.txt", root / "frame-0000000000000000000000010.pose.txt");
  ASSERT_EQ(read_scan(root).frames.size(), 3u);
  write_text(root / "frame-1234567890123456789012.depth.png", "");
  e = error_of([&] { read_scan(root); });
  EXPECT_NE(e.find("frame-1234567890123456789012.depth.png: the frame number has more than 18 digits"),
            std::string::npos) << e;
}

TEST(ReadScanSevenScenes, RealSample) {
  fs::path root = skelseg::testing::shared_dir() / "external/rgbd/tsdf-fusion-sample";
  if (!fs::exists(root)) GTEST_SKIP() << "no sample at " << root;
  Scan s = read_scan(root);
  EXPECT_EQ(s.format, "7scenes");
  EXPECT_EQ(s.name, "tsdf-fusion-sample");
  EXPECT_EQ(s.depth_scale, 1000.0);
  ASSERT_EQ(s.frames.size(), 25u);
  EXPECT_EQ(s.frames[0].depth.filename(), "frame-000015.depth.png");
  EXPECT_EQ(s.frames[24].depth.filename(), "frame-000111.depth.png");
  EXPECT_EQ(s.frames[0].color.filename(), "frame-000015.color.png");
  // intrinsics.K.txt of the sample.
  EXPECT_EQ(s.depth_intrinsics.width, 640);
  EXPECT_EQ(s.depth_intrinsics.height, 480);
  EXPECT_DOUBLE_EQ(s.depth_intrinsics.fx, 615.1951904296875);
  EXPECT_DOUBLE_EQ(s.depth_intrinsics.fy, 615.19525146484375);
  EXPECT_DOUBLE_EQ(s.depth_intrinsics.cx, 298.44268798828125);
  EXPECT_DOUBLE_EQ(s.depth_intrinsics.cy, 247.51919555664062);
  EXPECT_TRUE(s.frames[0].camera_to_world.isApprox(Eigen::Isometry3d::Identity(), 1e-12));
  // Later poses moved, and are exact rotations after reading.
  EXPECT_GT(s.frames[24].camera_to_world.translation().norm(), 0.01);
  Eigen::Matrix3d r = s.frames[24].camera_to_world.linear();
  EXPECT_LT((r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);

  cv::Mat d = load_depth(s, 0);
  EXPECT_EQ(d.type(), CV_16UC1);
  EXPECT_EQ(d.cols, 640);
  EXPECT_EQ(d.rows, 480);
  EXPECT_GT(cv::countNonZero(d), 640 * 480 / 4);  // a real depth map, mostly valid
  cv::Mat c = load_color(s, 0);
  EXPECT_EQ(c.type(), CV_8UC3);
  EXPECT_EQ(c.size(), cv::Size(640, 480));
}
