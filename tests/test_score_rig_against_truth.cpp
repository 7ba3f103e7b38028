// The rig scorer on a contact made by hand, where the truth is known exactly: two
// parallel truth sheets 2 mm apart facing each other (a belly's skin facing up, node A;
// a forearm's underside lying on it facing down, node B; A and B two tree hops apart
// through the root), and scored sheets between them as a cut mesh has them: one facing
// down, the forearm part's side of the cut, one facing up, the belly's. Each scored sheet
// is nearer the other side's truth sheet, so the closest point alone reads the wrong
// surface; the facing reads the right one.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "skelseg/synth/rigged_toy.h"
#include "skelseg/synth/score_rig_against_truth.h"
#include "skelseg/synth/truth.h"

namespace {

using namespace skelseg;
using V3 = Eigen::Vector3d;

constexpr int kRoot = 0, kA = 1, kB = 2;

// A square grid of cells x cells quads of side `side` (m) at height y, facing +y (up) or
// -y, its vertices appended to positions and its triangles to triangles.
void add_sheet(std::vector<V3>& positions, std::vector<std::array<int32_t, 3>>& triangles, double y, bool up,
               int cells = 10, double side = 0.02) {
  const int32_t first = int32_t(positions.size());
  for (int j = 0; j <= cells; ++j)
    for (int i = 0; i <= cells; ++i) positions.emplace_back(side * i / cells - side / 2, y, side * j / cells - side / 2);
  auto at = [&](int i, int j) { return first + j * (cells + 1) + i; };
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      // (x, z) counter-clockwise seen from +y is (i, j) -> (i, j+1) -> (i+1, j+1).
      if (up) {
        triangles.push_back({at(i, j), at(i, j + 1), at(i + 1, j + 1)});
        triangles.push_back({at(i, j), at(i + 1, j + 1), at(i + 1, j)});
      } else {
        triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      }
    }
}

Truth contact_truth() {
  auto toy = std::make_shared<RiggedToy>();
  toy->tree.names = {"root", "a", "b"};
  toy->tree.parent = {-1, kRoot, kRoot};
  toy->bones = toy->tree.bones();
  add_sheet(toy->positions, toy->triangles, 0.000, true);   // belly skin, facing up: all A
  add_sheet(toy->positions, toy->triangles, 0.002, false);  // forearm underside, facing down: all B
  const size_t per_sheet = toy->positions.size() / 2;
  toy->node_weights.assign(toy->positions.size() * 3, 0.0f);
  for (size_t v = 0; v < toy->positions.size(); ++v) toy->node_weights[v * 3 + (v < per_sheet ? kA : kB)] = 1.0f;
  toy->nodes = {V3(0, -0.01, 0), V3(0, -0.005, 0), V3(0, 0.007, 0)};
  toy->node_radii = {0.005, 0.005, 0.005};
  toy->outer.assign(toy->triangles.size(), 1);
  toy->bvh = TriangleBvh(toy->positions, toy->triangles);
  toy->index_outer_surface();
  Truth t;
  t.toy = "model";
  t.model.kind = "model";
  t.model.tree = toy->tree;
  t.model.nodes = toy->nodes;
  t.model.node_radii = toy->node_radii;
  t.model.rigged = toy;
  return t;
}

struct Scored {
  std::vector<V3> positions;
  std::vector<std::array<int32_t, 3>> triangles;
  std::vector<NodeWeights> weights;
};

// The forearm part's cut sheet at 0.6 mm (nearer the belly's skin), facing down, weighted
// to B; the belly part's at 1.4 mm (nearer the underside), facing up, weighted to A.
Scored cut_sheets() {
  Scored s;
  add_sheet(s.positions, s.triangles, 0.0006, false, 6, 0.012);
  const size_t forearm = s.positions.size();
  add_sheet(s.positions, s.triangles, 0.0014, true, 6, 0.012);
  for (size_t v = 0; v < s.positions.size(); ++v) s.weights.push_back({{v < forearm ? kB : kA, 1.0f}});
  return s;
}

TEST(ScoreRigAgainstTruth, ACutSheetReadsTheTruthSurfaceFacingItsWay) {
  const Truth t = contact_truth();
  const Scored s = cut_sheets();
  const RigScores r = score_rig_against_truth(t, s.positions, s.triangles, s.weights);
  EXPECT_EQ(r.scored, int64_t(s.positions.size()));
  EXPECT_DOUBLE_EQ(r.dominant_accuracy, 1.0);
  EXPECT_DOUBLE_EQ(r.gross_errors, 0.0);
  EXPECT_NEAR(r.weight_l1, 0.0, 1e-6);
  EXPECT_EQ(r.cross_part_triangles, 0);
}

TEST(ScoreRigAgainstTruth, WithoutTheFacingTheClosestPointReadsTheOtherSide) {
  const Truth t = contact_truth();
  const Scored s = cut_sheets();
  RigScoreOptions o;
  o.facing_slack = -1;
  const RigScores r = score_rig_against_truth(t, s.positions, s.triangles, s.weights, o);
  EXPECT_DOUBLE_EQ(r.dominant_accuracy, 0.0);
  EXPECT_DOUBLE_EQ(r.gross_errors, 1.0);  // A and B are two hops apart
  EXPECT_NEAR(r.weight_l1, 2.0, 1e-6);
}

TEST(ScoreRigAgainstTruth, AFacingSurfaceFartherThanTheSlackIsNotRead) {
  // The belly part's sheet alone, facing up but 1.4 mm above the belly skin: with a slack
  // under the 0.6 mm between the facing surface's distance (1.4 mm) and the closest (0.6
  // mm), the closest is read.
  const Truth t = contact_truth();
  Scored s;
  add_sheet(s.positions, s.triangles, 0.0014, true, 6, 0.012);
  for (size_t v = 0; v < s.positions.size(); ++v) s.weights.push_back({{kA, 1.0f}});
  RigScoreOptions o;
  o.facing_slack = 0.0005;
  EXPECT_DOUBLE_EQ(score_rig_against_truth(t, s.positions, s.triangles, s.weights, o).dominant_accuracy, 0.0);
  o.facing_slack = 0.001;
  EXPECT_DOUBLE_EQ(score_rig_against_truth(t, s.positions, s.triangles, s.weights, o).dominant_accuracy, 1.0);
}

}  // namespace
