// relabel_by_bone_shapes on hand-placed vertices whose right bone follows from the
// shapes by hand: a chain of four bones along x (a thick "chest", a thin "neck" leaving
// it, a flaring "forearm", a "paw"), graph distance |a - b|, cut threshold 3, in a world
// frame rotated and moved against the model frame.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdlib>

#include "skelseg/core/error.h"
#include "skelseg/mesh/relabel_by_bone_shapes.h"

namespace {

using namespace skelseg;

struct Chain {
  std::vector<BoneShape> shapes;  // world
  std::vector<std::vector<int>> graph;
  Eigen::Isometry3d world_to_model = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d model_to_world() const { return world_to_model.inverse(); }
};

// Bone b's points given in a "chain" frame along x; the world is that frame moved by
// chain_to_world, the model frame is the chain frame (so positions below are model).
Chain make_chain() {
  Chain c;
  Eigen::Isometry3d chain_to_world = Eigen::Isometry3d::Identity();
  chain_to_world.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  chain_to_world.pretranslate(Eigen::Vector3d(0.3, -0.1, 0.05));
  c.world_to_model = chain_to_world.inverse();
  auto at = [&](double x) { return Eigen::Vector3d(chain_to_world * Eigen::Vector3d(x, 0, 0)); };
  c.shapes = {BoneShape(at(0.0), 0.05, at(0.1), 0.05),   // 0: chest, thick
              BoneShape(at(0.1), 0.05, at(0.2), 0.01),   // 1: neck (parent end the chest's sphere)
              BoneShape(at(0.2), 0.01, at(0.3), 0.03),   // 2: forearm, flaring
              BoneShape(at(0.3), 0.03, at(0.4), 0.03)};  // 3: paw
  for (int a = 0; a < 4; ++a) {
    c.graph.emplace_back();
    for (int b = 0; b < 4; ++b) c.graph.back().push_back(std::abs(a - b));
  }
  return c;
}

Mesh mesh_of(const std::vector<std::pair<Eigen::Vector3f, int32_t>>& vertices,
             const std::vector<std::array<int32_t, 3>>& triangles) {
  Mesh m;
  for (const auto& [p, b] : vertices) {
    m.positions.push_back(p);
    m.bone.push_back(b);
    m.solid_voxel.push_back(0);
    m.part.push_back(0);
  }
  m.triangles = triangles;
  return m;
}

TEST(RelabelByBoneShapes, SkinOfAThinPartLeavingABulkyOneGoesToTheThinPart) {
  const Chain c = make_chain();
  // 0: on the neck's skin (0.001 outside its 0.01 m cylinder), 0.02 outside the chest's
  //    sphere, labelled chest (the voxel inside it lay in the chest's volume): neck.
  // 1: on the chest's skin, far from the neck's thin cylinder, labelled neck: chest.
  // 2: on the chest's skin, labelled chest: stays.
  // 3: no bone: stays none.
  // 4: inside the neck's full hull (a cone from the chest sphere) but 0.03 m off its
  //    judged (capped) cylinder and 0.005 m inside the chest: chest, not neck, since the
  //    chest's sphere is sized for the chest, not for the neck.
  Mesh m = mesh_of({{Eigen::Vector3f(0.17f, 0.011f, 0.f), 0},
                    {Eigen::Vector3f(0.05f, 0.f, 0.05f), 1},
                    {Eigen::Vector3f(0.f, -0.05f, 0.f), 0},
                    {Eigen::Vector3f(0.12f, 0.f, 0.f), -1},
                    {Eigen::Vector3f(0.12f, 0.04f, 0.f), 1}},
                   {{0, 1, 2}, {2, 3, 4}});
  const RelabelCounts counts = relabel_by_bone_shapes(m, c.shapes, c.world_to_model, c.graph, 3, 0.0);
  EXPECT_EQ(m.bone, (std::vector<int32_t>{1, 0, 0, -1, 0}));
  EXPECT_EQ(counts.relabelled, 3);
  EXPECT_EQ(counts.reverted, 0);
}

TEST(RelabelByBoneShapes, NeverMakesAnEdgeAcrossACut) {
  const Chain c = make_chain();
  // u (bone 1, deep in the chest) would go to 0 and w (bone 2, deep in the paw) to 3: the
  // edge u-w would join bones 3 apart, so both go back. x (bone 1, on the neck) stays.
  // In the second triangle the same moves are harmless: u2 -> 0 next to x2 (bone 1).
  Mesh m = mesh_of({{Eigen::Vector3f(0.02f, 0.f, 0.f), 1},
                    {Eigen::Vector3f(0.38f, 0.f, 0.f), 2},
                    {Eigen::Vector3f(0.15f, 0.f, 0.f), 1},
                    {Eigen::Vector3f(0.02f, 0.01f, 0.f), 1},
                    {Eigen::Vector3f(0.16f, 0.f, 0.f), 1},
                    {Eigen::Vector3f(0.15f, 0.005f, 0.f), 2}},
                   {{0, 1, 2}, {3, 4, 5}});
  const RelabelCounts counts = relabel_by_bone_shapes(m, c.shapes, c.world_to_model, c.graph, 3, 0.0);
  EXPECT_EQ(m.bone, (std::vector<int32_t>{1, 2, 1, 0, 1, 1}));
  EXPECT_EQ(counts.reverted, 2);
  EXPECT_EQ(counts.relabelled, 2);
  for (const auto& t : m.triangles)
    for (int e = 0; e < 3; ++e) EXPECT_LT(c.graph[size_t(m.bone[size_t(t[e])])][size_t(m.bone[size_t(t[(e + 1) % 3])])], 3);
}

TEST(RelabelByBoneShapes, OverridesTheVoxelOnlyWhereTheShapesAreDecisive) {
  const Chain c = make_chain();
  // 0: the neck-skin vertex of the first test (chest 0.0209 m outside, neck 0.001 m): it
  //    moves when the neck is deeper by more than the margin, 0.0199 m.
  // 1: on the neck's axis, labelled neck: inside its own shape, it stays, though the
  //    chest's sphere holds it deeper.
  auto run = [&](double margin) {
    Mesh m = mesh_of({{Eigen::Vector3f(0.17f, 0.011f, 0.f), 0}, {Eigen::Vector3f(0.1f, 0.f, 0.f), 1}}, {});
    relabel_by_bone_shapes(m, c.shapes, c.world_to_model, c.graph, 3, margin);
    return m.bone;
  };
  EXPECT_EQ(run(0.0), (std::vector<int32_t>{1, 1}));
  EXPECT_EQ(run(0.019), (std::vector<int32_t>{1, 1}));
  EXPECT_EQ(run(0.021), (std::vector<int32_t>{0, 1}));
}

TEST(RelabelByBoneShapes, RejectsMismatchedInputs) {
  const Chain c = make_chain();
  Mesh m = mesh_of({{Eigen::Vector3f(0.f, 0.f, 0.f), 7}}, {});
  EXPECT_THROW(relabel_by_bone_shapes(m, c.shapes, c.world_to_model, c.graph, 3, 0.0), InternalError);
  std::vector<std::vector<int>> short_graph(c.graph.begin(), c.graph.begin() + 2);
  EXPECT_THROW(relabel_by_bone_shapes(m, c.shapes, c.world_to_model, short_graph, 3, 0.0), InternalError);
  m.bone[0] = 0;
  EXPECT_THROW(relabel_by_bone_shapes(m, c.shapes, c.world_to_model, c.graph, 3, -1.0), InternalError);
}

}  // namespace
