#include "skelseg/io/read_annotations.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>

#include "skelseg/core/error.h"
#include "skelseg/skeleton/skeleton_template.h"
#include "support/testing.h"

using nlohmann::json;
using skelseg::Annotations;
using skelseg::InputError;
using skelseg::read_annotations;
using skelseg::testing::ScratchDir;
using skelseg::testing::write_text;

namespace {

using skelseg::testing::error_of;

// [[name, parent], ...]: built explicitly, as nlohmann reads {{"a", x}, ...} as an object.
json tree(const std::vector<std::pair<std::string, json>>& entries) {
  json out = json::array();
  for (const auto& [name, parent] : entries) out.push_back(json::array({name, parent}));
  return out;
}

json click(int frame, double u, double v) { return {{"frame", frame}, {"pixel", {u, v}}}; }

// A valid humanoid annotation: every node clicked in frames 0 and 1.
json valid_humanoid() {
  json nodes = json::object();
  int i = 0;
  for (const auto& name : skelseg::skeleton_template("humanoid").names) {
    nodes[name] = {{"clicks", {click(0, 100 + i, 200), click(1, 110 + i, 205)}}, {"radius", 0.02}};
    ++i;
  }
  nodes["head"] = {{"position", {0.01, 0.0, 0.17}}, {"radius", 0.05}};
  return {{"format", "skelseg-annotations/1"},
          {"ground", {{"clicks", {click(0, 102, 431.5), click(0, 540, 410), click(1, 320, 455)}}}},
          {"skeleton", {{"template", "humanoid"}, {"nodes", nodes}}}};
}

class ReadAnnotations : public ::testing::Test {
 protected:
  ScratchDir dir{"read_annotations"};
  std::filesystem::path file = dir / "annotations.json";

  Annotations read(const json& doc) {
    write_text(file, doc.dump(2));
    return read_annotations(file);
  }
  std::string error(const json& doc) {
    return error_of([&] { read(doc); });
  }
  std::string error_text(const std::string& text) {
    write_text(file, text);
    return error_of([&] { read_annotations(file); });
  }
  // Checks that the error names the file and the JSON pointer, and says `what`.
  void expect_error(const json& doc, const std::string& pointer, const std::string& what) {
    std::string e = error(doc);
    EXPECT_NE(e.find("annotations.json:" + pointer + ":"), std::string::npos) << e << "\n" << doc.dump();
    EXPECT_NE(e.find(what), std::string::npos) << e;
  }
};

}  // namespace

TEST_F(ReadAnnotations, ValidTemplate) {
  Annotations a = read(valid_humanoid());
  EXPECT_EQ(a.skeleton_template, "humanoid");
  ASSERT_EQ(a.tree.size(), 18);
  ASSERT_EQ(a.nodes.size(), 18u);
  ASSERT_EQ(a.ground.clicks.size(), 3u);
  EXPECT_EQ(a.ground.clicks[2].frame, 1);
  EXPECT_EQ(a.ground.clicks[0].pixel, Eigen::Vector2d(102, 431.5));
  EXPECT_EQ(a.ground.clicks[2].source, file.string() + ":/ground/clicks/2");
  int elbow = a.tree.index_of("l_elbow");
  ASSERT_GE(elbow, 0);
  const auto& n = a.nodes[elbow];
  ASSERT_EQ(n.clicks.size(), 2u);
  EXPECT_EQ(n.clicks[1].frame, 1);
  EXPECT_EQ(n.clicks[1].pixel, Eigen::Vector2d(110 + elbow, 205));  // parallel to tree.names
  EXPECT_EQ(n.clicks[1].source, file.string() + ":/skeleton/nodes/l_elbow/clicks/1");
  EXPECT_EQ(n.source, file.string() + ":/skeleton/nodes/l_elbow");
  EXPECT_DOUBLE_EQ(*n.radius, 0.02);
  EXPECT_FALSE(n.position);
  const auto& head = a.nodes[a.tree.index_of("head")];
  EXPECT_TRUE(head.clicks.empty());
  EXPECT_EQ(*head.position, Eigen::Vector3d(0.01, 0.0, 0.17));
}

TEST_F(ReadAnnotations, InlineTreeAndGroundVariants) {
  json doc = {{"format", "skelseg-annotations/1"},
              {"ground", {{"plane", {0, 0, 2, -1}}}},
              {"skeleton",
               {{"tree", tree({{"tail", "body"}, {"body", nullptr}, {"head", "body"}})},
                {"nodes",
                 {{"body", {{"position", {0, 0, 0.1}}}},
                  {"head", {{"position", {0, 0, 0.2}}, {"radius", 0.03}}},
                  {"tail", {{"clicks", {click(0, 1, 2), click(3, 4, 5)}}}}}}}}};
  Annotations a = read(doc);
  EXPECT_EQ(a.skeleton_template, "");
  EXPECT_EQ(a.tree.names, (std::vector<std::string>{"tail", "body", "head"}));
  EXPECT_EQ(a.tree.parent, (std::vector<int>{1, -1, 1}));
  EXPECT_EQ(a.nodes[0].clicks.size(), 2u);   // tail
  EXPECT_EQ(*a.nodes[2].position, Eigen::Vector3d(0, 0, 0.2));  // head
  EXPECT_FALSE(a.nodes[1].radius);
  ASSERT_TRUE(a.ground.plane);
  EXPECT_TRUE(a.ground.plane->isApprox(Eigen::Vector4d(0, 0, 1, -0.5)));  // unit normal

  doc["ground"] = {{"points", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}};
  a = read(doc);
  ASSERT_EQ(a.ground.points.size(), 3u);
  EXPECT_EQ(a.ground.points[1], Eigen::Vector3d(1, 0, 0));
}

TEST_F(ReadAnnotations, MissingExtraAndMisspelledNodes) {
  json doc = valid_humanoid();
  doc["skeleton"]["nodes"].erase("l_elbow");
  expect_error(doc, "/skeleton/nodes", "node \"l_elbow\" of the humanoid template is missing");

  doc = valid_humanoid();
  doc["skeleton"]["nodes"]["tail"] = {{"position", {0, 0, 0}}};
  expect_error(doc, "/skeleton/nodes/tail", "unknown node \"tail\"");

  doc = valid_humanoid();
  doc["skeleton"]["nodes"]["l_elbw"] = doc["skeleton"]["nodes"]["l_elbow"];
  doc["skeleton"]["nodes"].erase("l_elbow");
  expect_error(doc, "/skeleton/nodes/l_elbw", "did you mean \"l_elbow\"?");
}

TEST_F(ReadAnnotations, NodeClicks) {
  json doc = valid_humanoid();
  // json::array: a one-element braced list is the element itself under clang (nlohmann's
  // single-element initializer-list ambiguity), an array under gcc.
  doc["skeleton"]["nodes"]["l_knee"]["clicks"] = json::array({click(0, 1, 2)});
  expect_error(doc, "/skeleton/nodes/l_knee/clicks", "expected 2 or more clicks");

  doc["skeleton"]["nodes"]["l_knee"]["clicks"] = {click(4, 1, 2), click(4, 10, 20), click(4, 3, 3)};
  expect_error(doc, "/skeleton/nodes/l_knee/clicks", "at least 2 different frames");

  doc["skeleton"]["nodes"]["l_knee"] = {{"radius", 0.02}};
  expect_error(doc, "/skeleton/nodes/l_knee", "needs \"clicks\"");

  doc = valid_humanoid();
  doc["skeleton"]["nodes"]["l_knee"]["clicks"][1]["frame"] = -1;
  expect_error(doc, "/skeleton/nodes/l_knee/clicks/1/frame", "whole number from 0");
  doc["skeleton"]["nodes"]["l_knee"]["clicks"][1]["frame"] = 1.5;
  expect_error(doc, "/skeleton/nodes/l_knee/clicks/1/frame", "whole number");

  doc = valid_humanoid();
  doc["skeleton"]["nodes"]["l_knee"]["clicks"][0]["pixel"] = {"12", 4};
  expect_error(doc, "/skeleton/nodes/l_knee/clicks/0/pixel/0", "expected a number, got the string");
  doc["skeleton"]["nodes"]["l_knee"]["clicks"][0]["pixel"] = {12};
  expect_error(doc, "/skeleton/nodes/l_knee/clicks/0/pixel", "expected an array of 2 numbers");
}

TEST_F(ReadAnnotations, Radius) {
  json doc = valid_humanoid();
  doc["skeleton"]["nodes"]["r_hand"]["radius"] = 0;
  expect_error(doc, "/skeleton/nodes/r_hand/radius", "expected a positive number, got 0");
  doc["skeleton"]["nodes"]["r_hand"]["radius"] = -0.01;
  expect_error(doc, "/skeleton/nodes/r_hand/radius", "expected a positive number, got -0.01");
  doc["skeleton"]["nodes"]["r_hand"]["radius"] = "big";
  expect_error(doc, "/skeleton/nodes/r_hand/radius", "got the string \"big\"");
  doc["skeleton"]["nodes"]["r_hand"].erase("radius");
  EXPECT_FALSE(read(doc).nodes[read(doc).tree.index_of("r_hand")].radius);
}

TEST_F(ReadAnnotations, NonFiniteNumberNamesFileAndLine) {
  json doc = valid_humanoid();
  std::string text = doc.dump(2);
  // JSON cannot hold inf; 1e999 overflows a double.
  size_t at = text.find("0.05");  // head's radius
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 4, "1e999");
  int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
  std::string e = error_text(text);
  EXPECT_NE(e.find("annotations.json:line " + std::to_string(line) + ":"), std::string::npos) << e;
  EXPECT_NE(e.find("1e999"), std::string::npos) << e;
}

TEST_F(ReadAnnotations, Ground) {
  json doc = valid_humanoid();
  doc["ground"]["clicks"].erase(2);
  expect_error(doc, "/ground/clicks", "expected 3 or more clicks");

  doc["ground"] = {{"points", {{0, 0, 0}, {1, 0, 0}}}};
  expect_error(doc, "/ground/points", "expected 3 or more points");

  doc["ground"] = {{"points", {{0, 0, 0}, {1, 0, 0}, {0, std::numeric_limits<double>::infinity(), 0}}}};  // dumped as null
  expect_error(doc, "/ground/points/2/1", "expected a number");

  doc["ground"] = {{"plane", {0, 0, 0, 1}}};
  expect_error(doc, "/ground/plane", "normal (a, b, c) is zero");

  doc["ground"] = {{"plane", {0, 0, 1}}};
  expect_error(doc, "/ground/plane", "expected an array of 4 numbers");

  doc["ground"] = {{"plane", {0, 0, 1, 0}}, {"points", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}};
  expect_error(doc, "/ground", "give only one of");

  doc["ground"] = json::object();
  expect_error(doc, "/ground", "expected one of");

  doc["ground"] = {{"plan", {0, 0, 1, 0}}};
  expect_error(doc, "/ground/plan", "unknown field \"plan\"");
}

TEST_F(ReadAnnotations, FormatAndUnknownFields) {
  json doc = valid_humanoid();
  doc["format"] = "skelseg-annotations/2";
  expect_error(doc, "/format", "unknown format \"skelseg-annotations/2\"");

  doc = valid_humanoid();
  doc["skeleton"]["nodes"]["head"]["radus"] = 0.1;
  expect_error(doc, "/skeleton/nodes/head/radus", "unknown field \"radus\"");

  doc = valid_humanoid();
  doc["notes"] = "hi";
  expect_error(doc, "/notes", "unknown field");

  doc = valid_humanoid();
  doc["skeleton"]["template"] = "humanod";
  expect_error(doc, "/skeleton/template", "did you mean \"humanoid\"?");

  doc = valid_humanoid();
  doc["skeleton"]["tree"] = tree({{"pelvis", nullptr}});
  expect_error(doc, "/skeleton", "not both");

  EXPECT_NE(error_text("{\"format\": ").find("annotations.json: not valid JSON"), std::string::npos);
  EXPECT_NE(error_of([&] { read_annotations(dir / "nope.json"); }).find("nope.json: file does not exist"),
            std::string::npos);
}

TEST_F(ReadAnnotations, InlineTreeErrors) {
  json doc = {{"format", "skelseg-annotations/1"},
              {"ground", {{"plane", {0, 0, 1, 0}}}},
              {"skeleton",
               {{"tree", tree({{"a", nullptr}, {"b", "c"}, {"c", "b"}})},
                {"nodes",
                 {{"a", {{"position", {0, 0, 0}}}},
                  {"b", {{"position", {0, 0, 0}}}},
                  {"c", {{"position", {0, 0, 0}}}}}}}}};
  expect_error(doc, "/skeleton/tree", "cycle");

  doc["skeleton"]["tree"] = tree({{"a", nullptr}, {"b", nullptr}, {"c", "b"}});
  expect_error(doc, "/skeleton/tree", "2 roots (\"a\" and \"b\")");

  doc["skeleton"]["tree"] = tree({{"a", nullptr}, {"b", "a"}, {"c", "bb"}});
  expect_error(doc, "/skeleton/tree/2/1", "unknown parent \"bb\"");

  doc["skeleton"]["tree"] = tree({{"a", nullptr}, {"b", "a"}, {"b", "a"}, {"c", "a"}});
  expect_error(doc, "/skeleton/tree/2/0", "declared twice");

  doc["skeleton"]["tree"] = tree({{"a", nullptr}, {"b", "a"}});
  expect_error(doc, "/skeleton/nodes/c", "unknown node \"c\"");

  doc["skeleton"]["tree"] = tree({{"a", nullptr}, {"b", "a"}, {"c", "a"}, {"d", "c"}});
  expect_error(doc, "/skeleton/nodes", "node \"d\" of the tree");
}

TEST_F(ReadAnnotations, CheckedAgainstScan) {
  Annotations a = read(valid_humanoid());
  skelseg::Scan scan;
  scan.description = "/data/bear/scan.json";
  scan.frames.resize(2);
  scan.color_intrinsics.width = 640;
  scan.color_intrinsics.height = 480;
  EXPECT_NO_THROW(skelseg::check_annotations_against_scan(a, scan));

  json doc = valid_humanoid();
  doc["skeleton"]["nodes"]["l_wrist"]["clicks"][1]["frame"] = 2;
  a = read(doc);
  std::string e = error_of([&] { skelseg::check_annotations_against_scan(a, scan); });
  EXPECT_NE(e.find("annotations.json:/skeleton/nodes/l_wrist/clicks/1: frame 2 is not in the scan"),
            std::string::npos) << e;
  EXPECT_NE(e.find("2 frames"), std::string::npos) << e;

  doc = valid_humanoid();
  doc["ground"]["clicks"][1]["pixel"] = {640.0, 10.0};  // one past the last column
  a = read(doc);
  e = error_of([&] { skelseg::check_annotations_against_scan(a, scan); });
  EXPECT_NE(e.find("annotations.json:/ground/clicks/1: pixel (640, 10) lies outside the 640x480"),
            std::string::npos) << e;
  doc["ground"]["clicks"][1]["pixel"] = {639.4, 479.4};  // inside the last pixel
  a = read(doc);
  EXPECT_NO_THROW(skelseg::check_annotations_against_scan(a, scan));
}
