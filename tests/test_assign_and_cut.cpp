// Bone assignment and cuts: the skeleton graph geodesic on the humanoid template, ties
// and unreachable voxels in assignment, and a synthetic two-leg solid whose legs touch:
// the contact faces between the legs (graph distance 3) are cut, faces between bones
// that share a node are not, and cut masks agree on both sides of each face.
#include <gtest/gtest.h>

#include <limits>

#include <cmath>
#include <set>

#include "distance_solids.h"
#include "skelseg/distance/bone_distances.h"
#include "skelseg/distance/bone_seeds.h"
#include "skelseg/segment/assign_bones.h"
#include "skelseg/segment/bone_graph_distances.h"
#include "skelseg/segment/cut_edges.h"
#include "skelseg/skeleton/skeleton_template.h"

namespace {

using namespace skelseg;
using skelseg::testing::make_grid;
using skelseg::testing::make_mask;
constexpr float kInf = std::numeric_limits<float>::infinity();

int bone_of(const SkeletonTree& t, const std::string& parent, const std::string& child) {
  const auto bones = t.bones();
  for (size_t b = 0; b < bones.size(); ++b)
    if (bones[b] == std::make_pair(t.index_of(parent), t.index_of(child))) return int(b);
  return -1;
}

TEST(BoneGraphDistances, HumanoidTemplate) {
  const SkeletonTree t = skeleton_template("humanoid");
  const auto D = bone_graph_distances(t);
  ASSERT_EQ(D.size(), 17u);
  const int l_thigh = bone_of(t, "l_hip", "l_knee"), r_thigh = bone_of(t, "r_hip", "r_knee");
  const int l_hipb = bone_of(t, "pelvis", "l_hip"), r_hipb = bone_of(t, "pelvis", "r_hip");
  const int belly = bone_of(t, "pelvis", "spine"), l_upper = bone_of(t, "l_shoulder", "l_elbow");
  const int l_fore = bone_of(t, "l_elbow", "l_wrist");
  EXPECT_EQ(D[l_thigh][l_thigh], 0);
  EXPECT_EQ(D[l_thigh][l_hipb], 1);  // parent/child
  EXPECT_EQ(D[l_hipb][r_hipb], 1);   // siblings share the pelvis
  EXPECT_EQ(D[l_hipb][belly], 1);
  EXPECT_EQ(D[l_thigh][r_thigh], 3);
  EXPECT_EQ(D[l_upper][belly], 3);
  EXPECT_EQ(D[l_fore][belly], 4);
  for (size_t a = 0; a < D.size(); ++a)
    for (size_t b = 0; b < D.size(); ++b) EXPECT_EQ(D[a][b], D[b][a]);
}

TEST(AssignBones, NearestBoneTiesToLowestAndUnreachable) {
  const std::vector<std::vector<float>> d = {{1, 2, kInf, 3}, {0.5f, 2, kInf, 4}, {2, 1, kInf, 3}};
  const BoneAssignment a = assign_bones(d);
  EXPECT_EQ(a.bone, (std::vector<int32_t>{1, 2, -1, 0}));
  EXPECT_EQ(a.unreachable, 1);
  EXPECT_EQ(a.voxels_per_bone, (std::vector<int64_t>{1, 1, 1}));
  EXPECT_THROW(assign_bones({{1, 2}, {1}}), std::invalid_argument);
}

// The relative cost (assign_bones.h), on one voxel against given fields. (1) A thin limb
// lying across a fat body, inside the body's hull: the voxel on the limb's axis is a seed
// of both; plain distances tie and the deeper (body) shape wins, the relative cost gives it
// to the limb (0 of its radii against 0.71 of the body's). (2) A fat part's skin 10 mm
// outside its seeds beside a thin limb 3 mm away: plain distances give it to the limb, the
// relative cost to the fat part ((30+10)/31 against (4+3)/5 of their radii).
TEST(AssignBones, RelativeCostKeepsThinLimbsAndFatPartsSkin) {
  VolumeGrid grid;
  grid.dims = Eigen::Vector3i(1, 1, 1);
  grid.voxel_size = 0.001;
  const Eigen::Vector3d p(0.02, 0.015, 0);
  grid.grid_to_world = Eigen::Translation3d(p - grid.voxel_center_world(0, 0, 0));
  const SolidIndex index = make_solid_index(grid, std::vector<uint8_t>{1});
  AssignOptions relative;
  relative.relative_softening_m = 0.001;
  const std::vector<BoneShape> across = {
      BoneShape(Eigen::Vector3d::Zero(), 0.02, Eigen::Vector3d(0.04, 0, 0), 0.02),                     // body
      BoneShape(Eigen::Vector3d(0, 0.015, 0), 0.004, Eigen::Vector3d(0.04, 0.015, 0), 0.004)};         // limb
  const std::vector<std::vector<float>> seeds_of_both = {{0.0f}, {0.0f}};
  EXPECT_EQ(assign_bones(seeds_of_both, &index, &across).bone, (std::vector<int32_t>{0}));
  EXPECT_EQ(assign_bones(seeds_of_both, &index, &across, relative).bone, (std::vector<int32_t>{1}));
  const std::vector<BoneShape> beside = {
      BoneShape(Eigen::Vector3d(0, -0.04, 0), 0.03, Eigen::Vector3d(0.04, -0.04, 0), 0.03),            // fat part
      BoneShape(Eigen::Vector3d(0, 0.022, 0), 0.004, Eigen::Vector3d(0.04, 0.022, 0), 0.004)};         // thin limb
  const std::vector<std::vector<float>> skin = {{0.010f}, {0.003f}};
  EXPECT_EQ(assign_bones(skin, &index, &beside).bone, (std::vector<int32_t>{1}));
  EXPECT_EQ(assign_bones(skin, &index, &beside, relative).bone, (std::vector<int32_t>{0}));
  // Unreached bones (infinite fields) never win; nothing reached: -1.
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(assign_bones({{inf}, {0.003f}}, &index, &beside, relative).bone, (std::vector<int32_t>{1}));
  EXPECT_EQ(assign_bones({{inf}, {inf}}, &index, &beside, relative).bone, (std::vector<int32_t>{-1}));
}

// A thin branch (a tail) leaving a big body sphere: a voxel inside that sphere, 15 mm up
// the branch's axis, is a distance-0 seed of both bones. The branch's full hull holds it
// deeper (22.5 mm from its cone vs 15 mm from the body capsule), but the sphere is the
// body's: judged with its parent end capped at its 5 mm tip, the branch holds it 5 mm deep.
TEST(AssignBones, ThinBranchDoesNotWinTheBodySphereItLeaves) {
  VolumeGrid grid;
  grid.dims = Eigen::Vector3i(1, 1, 1);
  grid.voxel_size = 0.001;
  const Eigen::Vector3d p(0, 0.015, 0);
  grid.grid_to_world = Eigen::Translation3d(p - grid.voxel_center_world(0, 0, 0));
  const SolidIndex index = make_solid_index(grid, std::vector<uint8_t>{1});
  ASSERT_NEAR((index.center_world(0) - p).norm(), 0.0, 1e-12);
  const std::vector<BoneShape> shapes = {
      BoneShape(Eigen::Vector3d::Zero(), 0.03, Eigen::Vector3d(0.04, 0, 0), 0.03),   // body
      BoneShape(Eigen::Vector3d::Zero(), 0.03, Eigen::Vector3d(0, 0.05, 0), 0.005)}; // tail
  ASSERT_LT(shapes[1].signed_distance(p), shapes[0].signed_distance(p));  // the full hulls
  const std::vector<std::vector<float>> d = {{0.0f}, {0.0f}};
  EXPECT_EQ(assign_bones(d, &index, &shapes).bone, (std::vector<int32_t>{0}));
  // Reversed order: the rule, not the lowest index, decides.
  const std::vector<BoneShape> reversed = {shapes[1], shapes[0]};
  EXPECT_EQ(assign_bones(d, &index, &reversed).bone, (std::vector<int32_t>{1}));
}

// Two legs: bars x in [4,12) and [12,20) touching at the x = 11|12 face, y in [0, 40),
// joined by a hip block y in [40, 48). Tree: pelvis -> l_hip -> l_foot, pelvis -> r_hip
// -> r_foot; bones 0 = pelvis->l_hip, 1 = l_hip->l_foot, 2 = pelvis->r_hip,
// 3 = r_hip->r_foot. Legs (1, 3) are 3 apart; everything else at most 2.
struct TwoLegs {
  VolumeGrid grid = make_grid(24, 50, 8, 0.002);
  SkeletonTree tree;
  SolidIndex index;
  BoneAssignment assignment;
  std::vector<std::vector<int>> graph;
  TwoLegs() {
    tree.names = {"pelvis", "l_hip", "l_foot", "r_hip", "r_foot"};
    tree.parent = {-1, 0, 1, 0, 3};
    index = make_solid_index(grid, make_mask(grid, [](int i, int j, int k) {
      return i >= 4 && i < 20 && j < 48 && k >= 0 && k < 8;
    }));
    auto at = [&](double i, double j) {
      return Eigen::Vector3d((i + 0.5) * grid.voxel_size, (j + 0.5) * grid.voxel_size, 3.5 * grid.voxel_size);
    };
    const std::vector<Eigen::Vector3d> node = {at(11.5, 44), at(7.5, 38), at(7.5, 2), at(15.5, 38),
                                               at(15.5, 2)};
    const double r = 3.0 * grid.voxel_size;
    std::vector<std::vector<int32_t>> seeds;
    for (const auto& [p, c] : tree.bones()) {
      const BoneSeeds s = bone_seeds(index, BoneShape(node[p], r, node[c], r));
      EXPECT_FALSE(s.fallback);
      seeds.push_back(s.voxels);
    }
    assignment = assign_bones(bone_distances(index, seeds));
    graph = bone_graph_distances(tree);
  }
};

TEST(CutEdges, TouchingLegsAreCutAndNeighbouringBonesAreNot) {
  const TwoLegs legs;
  ASSERT_EQ(legs.graph[1][3], 3);
  ASSERT_EQ(legs.assignment.unreachable, 0);
  const auto& bone = legs.assignment.bone;
  const SolidIndex& idx = legs.index;
  // Low in the legs every voxel belongs to its own leg.
  for (int32_t s = 0; s < idx.size(); ++s) {
    const Eigen::Vector3i v = idx.voxel(s);
    if (v.y() < 30) {
      EXPECT_EQ(bone[s], v.x() < 12 ? 1 : 3) << v.transpose();
    }
  }
  const CutEdges cuts = cut_edges(idx, bone, legs.graph);
  int64_t expected_cuts = 0;
  for (int32_t s = 0; s < idx.size(); ++s)
    for (int dir = 0; dir < 6; ++dir) {
      const int32_t u = idx.neighbours[s][dir];
      const bool cut = cuts.cut_mask[s] >> dir & 1;
      if (u < 0) {
        EXPECT_FALSE(cut);
        continue;
      }
      EXPECT_EQ(cut, bool(cuts.cut_mask[u] >> (dir ^ 1) & 1));  // both sides agree
      EXPECT_EQ(cut, legs.graph[bone[s]][bone[u]] >= 3);
      expected_cuts += cut && (dir & 1);
    }
  EXPECT_EQ(cuts.cut_pairs, expected_cuts);
  // Every contact face between the legs low down is cut; none inside a leg.
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 30; ++j) {
      EXPECT_TRUE(cuts.cut_mask[idx.find(11, j, k)] & (1 << 1)) << j << " " << k;
      EXPECT_EQ(cuts.cut_mask[idx.find(8, j, k)], 0);
    }
  EXPECT_GE(cuts.cut_pairs, 30 * 8);
  // Adjacent pairs: 16x48x8 box.
  EXPECT_EQ(cuts.adjacent_pairs, int64_t(15) * 48 * 8 + 16 * 47 * 8 + 16 * 48 * 7);
  // Threshold 4: legs stay fused.
  CutEdgesOptions loose;
  loose.threshold = 4;
  EXPECT_EQ(cut_edges(idx, bone, legs.graph, loose).cut_pairs, 0);
}

TEST(CutEdges, UnreachableVoxelsAreNeverCut) {
  const VolumeGrid g = make_grid(4, 1, 1, 0.01);
  const SolidIndex idx = make_solid_index(g, std::vector<uint8_t>(4, 1));
  const std::vector<std::vector<int>> graph = {{0, 5}, {5, 0}};
  const CutEdges c = cut_edges(idx, {0, -1, 1, 0}, graph);
  EXPECT_EQ(c.adjacent_pairs, 3);
  EXPECT_EQ(c.cut_pairs, 1);  // only 2-3 (bones 1, 0); pairs touching -1 stay
  EXPECT_EQ(c.cut_mask, (std::vector<uint8_t>{0, 0, 2, 1}));
}

}  // namespace
