#include "skelseg/skeleton/skeleton_template.h"

#include <gtest/gtest.h>

#include <map>
#include <stdexcept>

using skelseg::check_tree;
using skelseg::skeleton_template;
using skelseg::SkeletonTree;

namespace {
// child -> parent, transcribed by hand from FORMATS.md section 2 ("" for the root).
std::map<std::string, std::string> parents_of(const SkeletonTree& t) {
  std::map<std::string, std::string> out;
  for (int i = 0; i < t.size(); ++i) out[t.names[i]] = t.parent[i] < 0 ? "" : t.names[t.parent[i]];
  return out;
}
}  // namespace

TEST(SkeletonTemplate, HumanoidMatchesFormats) {
  SkeletonTree t = skeleton_template("humanoid");
  EXPECT_EQ(t.size(), 18);
  EXPECT_EQ(t.bones().size(), 17u);
  EXPECT_EQ(t.names[t.root()], "pelvis");
  std::map<std::string, std::string> expected = {
      {"pelvis", ""},           {"spine", "pelvis"},     {"neck", "spine"},
      {"head", "neck"},         {"l_shoulder", "neck"},  {"l_elbow", "l_shoulder"},
      {"l_wrist", "l_elbow"},   {"l_hand", "l_wrist"},   {"r_shoulder", "neck"},
      {"r_elbow", "r_shoulder"}, {"r_wrist", "r_elbow"}, {"r_hand", "r_wrist"},
      {"l_hip", "pelvis"},      {"l_knee", "l_hip"},     {"l_foot", "l_knee"},
      {"r_hip", "pelvis"},      {"r_knee", "r_hip"},     {"r_foot", "r_knee"}};
  EXPECT_EQ(parents_of(t), expected);
  EXPECT_EQ(check_tree(t), "");
}

TEST(SkeletonTemplate, QuadrupedMatchesFormats) {
  SkeletonTree t = skeleton_template("quadruped");
  EXPECT_EQ(t.size(), 20);
  EXPECT_EQ(t.bones().size(), 19u);
  EXPECT_EQ(t.names[t.root()], "pelvis");
  std::map<std::string, std::string> expected = {
      {"pelvis", ""},             {"spine", "pelvis"},       {"chest", "spine"},
      {"neck", "chest"},          {"head", "neck"},          {"nose", "head"},
      {"tail_mid", "pelvis"},     {"tail_tip", "tail_mid"},  {"fl_shoulder", "chest"},
      {"fl_elbow", "fl_shoulder"}, {"fl_paw", "fl_elbow"},   {"fr_shoulder", "chest"},
      {"fr_elbow", "fr_shoulder"}, {"fr_paw", "fr_elbow"},   {"bl_hip", "pelvis"},
      {"bl_knee", "bl_hip"},      {"bl_paw", "bl_knee"},     {"br_hip", "pelvis"},
      {"br_knee", "br_hip"},      {"br_paw", "br_knee"}};
  EXPECT_EQ(parents_of(t), expected);
  EXPECT_EQ(check_tree(t), "");
}

TEST(SkeletonTemplate, UnknownNameThrows) {
  EXPECT_THROW(skeleton_template("octopus"), std::invalid_argument);
  EXPECT_THROW(skeleton_template("Humanoid"), std::invalid_argument);
}

TEST(CheckTree, FindsEachProblem) {
  SkeletonTree ok{{"a", "b", "c"}, {-1, 0, 1}};
  EXPECT_EQ(check_tree(ok), "");

  SkeletonTree cycle{{"a", "b", "c", "d"}, {-1, 2, 3, 1}};  // b -> c -> d -> b
  std::string e = check_tree(cycle);
  EXPECT_NE(e.find("cycle"), std::string::npos) << e;
  EXPECT_NE(e.find("d -> b"), std::string::npos) << e;  // names the nodes on the cycle
  EXPECT_EQ(e.find("a ->"), std::string::npos) << e;    // and not the root

  SkeletonTree two_roots{{"a", "b", "c"}, {-1, -1, 0}};
  e = check_tree(two_roots);
  EXPECT_NE(e.find("2 roots"), std::string::npos) << e;
  EXPECT_NE(e.find("\"a\" and \"b\""), std::string::npos) << e;

  SkeletonTree no_root{{"a", "b"}, {1, 0}};
  EXPECT_NE(check_tree(no_root).find("no root"), std::string::npos);

  SkeletonTree self{{"a", "b"}, {-1, 1}};
  EXPECT_NE(check_tree(self).find("its own parent"), std::string::npos);

  SkeletonTree unknown_parent{{"a", "b"}, {-1, 7}};
  EXPECT_NE(check_tree(unknown_parent).find("\"b\" has an unknown parent"), std::string::npos);

  SkeletonTree duplicate{{"a", "b", "b"}, {-1, 0, 0}};
  EXPECT_NE(check_tree(duplicate).find("\"b\" is declared twice"), std::string::npos);

  EXPECT_NE(check_tree(SkeletonTree{}).find("no nodes"), std::string::npos);
}
