// The cache forms of the mesh, rig and report-figure artifacts: what is stored comes back
// field for field, and a truncated or foreign entry is refused (the cache then recomputes).
#include <gtest/gtest.h>

#include "skelseg/mesh/register_mesh_stages.h"
#include "skelseg/report/register_report_stages.h"
#include "skelseg/skin/register_skin_stages.h"

namespace {

using namespace skelseg;

Mesh small_mesh() {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  m.colors = {{{1, 2, 3}}, {{4, 5, 6}}, {{7, 8, 9}}};
  m.bone = {0, 1, -1};
  m.solid_voxel = {5, 6, 7};
  m.part = {0, 0, 0};
  m.triangles = {{0, 1, 2}};
  return m;
}

void expect_same(const Mesh& a, const Mesh& b) {
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.colors, b.colors);
  EXPECT_EQ(a.bone, b.bone);
  EXPECT_EQ(a.solid_voxel, b.solid_voxel);
  EXPECT_EQ(a.part, b.part);
  EXPECT_EQ(a.triangles, b.triangles);
}

TEST(RigArtifacts, MeshRoundTrip) {
  const Mesh m = small_mesh();
  expect_same(ArtifactTraits<Mesh>::deserialize(ArtifactTraits<Mesh>::serialize(m)), m);
  std::string bytes = ArtifactTraits<Mesh>::serialize(m);
  bytes.resize(bytes.size() - 5);
  EXPECT_ANY_THROW(ArtifactTraits<Mesh>::deserialize(bytes));
}

TEST(RigArtifacts, RigRoundTrip) {
  Rig r;
  r.name = "bear";
  r.joints = {{"pelvis", -1, {0, 0.05, 0}}, {"spine", 0, {0, 0.1, 0.01}}};
  r.mesh = small_mesh();
  r.skin.joints = {{{0, 0, 0, 0}}, {{1, 0, 0, 0}}, {{1, 0, 0, 0}}};
  r.skin.weights = {{{1, 0, 0, 0}}, {{0.75f, 0.25f, 0, 0}}, {{1, 0, 0, 0}}};
  const Rig back = ArtifactTraits<Rig>::deserialize(ArtifactTraits<Rig>::serialize(r));
  EXPECT_EQ(back.name, r.name);
  ASSERT_EQ(back.joints.size(), 2u);
  EXPECT_EQ(back.joints[1].name, "spine");
  EXPECT_EQ(back.joints[1].parent, 0);
  EXPECT_EQ(back.joints[1].position, r.joints[1].position);
  expect_same(back.mesh, r.mesh);
  EXPECT_EQ(back.skin.joints, r.skin.joints);
  EXPECT_EQ(back.skin.weights, r.skin.weights);
  EXPECT_ANY_THROW(ArtifactTraits<Rig>::deserialize(ArtifactTraits<Mesh>::serialize(r.mesh)));
}

TEST(RigArtifacts, ReportFiguresRoundTrip) {
  ReportFigures f;
  f.sections = {{"Mesh", "intro", {{"front", "by bone", std::string("\x89PNG\0abc", 8)}, {"side", "", "xyz"}}},
                {"Empty", "", {}}};
  const ReportFigures back = ArtifactTraits<ReportFigures>::deserialize(ArtifactTraits<ReportFigures>::serialize(f));
  ASSERT_EQ(back.sections.size(), 2u);
  EXPECT_EQ(back.sections[0].intro, "intro");
  ASSERT_EQ(back.sections[0].figures.size(), 2u);
  EXPECT_EQ(back.sections[0].figures[0].png, f.sections[0].figures[0].png);
  EXPECT_EQ(back.sections[0].figures[1].title, "side");
  EXPECT_TRUE(back.sections[1].figures.empty());
}

}  // namespace
