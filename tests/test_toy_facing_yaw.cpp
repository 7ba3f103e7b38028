// The toy's facing from its named nodes: a humanoid and a quadruped turned to any yaw are
// read back at that yaw; crossed paws do not flip it (the shoulders and hips decide); a
// quadruped whose shoulders and hips sit on its spine (as the fox's artist put them) is
// read from its elbows and knees; a tree without left/right names faces +Z; and the
// report's front view then shows the toy's front.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "skelseg/render/render_mesh.h"
#include "skelseg/skeleton/skeleton_template.h"
#include "skelseg/skeleton/toy_facing_yaw.h"

namespace {

using namespace skelseg;
using V3 = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;

// Positions for a template's nodes, facing +Z (its left towards +X): each node at a
// height by its depth in the tree, l_/fl_/bl_ at x = +side, r_/fr_/br_ at x = -side,
// front legs (fl_, fr_) and the head forward (+z), hind legs and tail back.
std::vector<V3> facing_plus_z(const SkeletonTree& tree, double side = 0.03) {
  std::vector<V3> p(size_t(tree.size()));
  for (int n = 0; n < tree.size(); ++n) {
    const std::string& name = tree.names[size_t(n)];
    int depth = 0;
    for (int a = tree.parent[size_t(n)]; a >= 0; a = tree.parent[size_t(a)]) ++depth;
    double x = 0, z = 0;
    if (name.rfind("l_", 0) == 0 || name.rfind("fl_", 0) == 0 || name.rfind("bl_", 0) == 0) x = side;
    if (name.rfind("r_", 0) == 0 || name.rfind("fr_", 0) == 0 || name.rfind("br_", 0) == 0) x = -side;
    if (name.rfind("f", 0) == 0 || name == "head" || name == "nose" || name == "neck" || name == "chest") z = 0.05;
    if (name.rfind("b", 0) == 0 || name.rfind("tail", 0) == 0) z = -0.05;
    p[size_t(n)] = V3(x, 0.2 - 0.02 * depth, z);
  }
  return p;
}

std::vector<V3> turned_by(const std::vector<V3>& p, double yaw) {
  std::vector<V3> out;
  for (const V3& x : p) out.push_back(Eigen::AngleAxisd(yaw, V3::UnitY()) * x);
  return out;
}

double angle_between(double a, double b) { return std::abs(std::remainder(a - b, 2 * kPi)); }

TEST(ToyFacingYaw, TemplatesTurnedToAnyYawAreReadAtThatYaw) {
  for (const char* kind : {"humanoid", "quadruped"}) {
    const SkeletonTree tree = skeleton_template(kind);
    for (double yaw : {0.0, 0.7, 2.0, -2.9, -1.2}) {
      const double got = toy_facing_yaw(tree, turned_by(facing_plus_z(tree), yaw));
      EXPECT_LT(angle_between(got, yaw), 1e-9) << kind << " yaw " << yaw;
    }
  }
}

TEST(ToyFacingYaw, CrossedPawsDoNotFlipIt) {
  const SkeletonTree tree = skeleton_template("quadruped");
  std::vector<V3> p = facing_plus_z(tree);
  std::swap(p[size_t(tree.index_of("fl_paw"))], p[size_t(tree.index_of("fr_paw"))]);
  std::swap(p[size_t(tree.index_of("fl_elbow"))], p[size_t(tree.index_of("fr_elbow"))]);
  std::swap(p[size_t(tree.index_of("bl_paw"))], p[size_t(tree.index_of("br_paw"))]);
  std::swap(p[size_t(tree.index_of("bl_knee"))], p[size_t(tree.index_of("br_knee"))]);
  // Summed over every pair, the toy's left would now point right.
  EXPECT_LT(angle_between(toy_facing_yaw(tree, turned_by(p, 1.0)), 1.0), 1e-9);
}

TEST(ToyFacingYaw, ShouldersOnTheSpineAreReadFromTheElbows) {
  const SkeletonTree tree = skeleton_template("quadruped");
  std::vector<V3> p = facing_plus_z(tree);
  for (const char* n : {"fl_shoulder", "fr_shoulder", "bl_hip", "br_hip"}) p[size_t(tree.index_of(n))].x() = 0.0005 * (n[1] == 'l' ? 1 : -1);
  // Turned so that the shoulders' sliver of lateral offset alone would point elsewhere.
  EXPECT_LT(angle_between(toy_facing_yaw(tree, turned_by(p, -0.4)), -0.4), 1e-9);
}

TEST(ToyFacingYaw, WithoutLeftAndRightNamesItFacesPlusZ) {
  SkeletonTree tree;
  tree.names = {"root", "arm_a", "arm_b"};
  tree.parent = {-1, 0, 0};
  EXPECT_EQ(toy_facing_yaw(tree, {V3(0, 0, 0), V3(0.05, 0, 0), V3(-0.05, 0, 0.02)}), 0.0);
  EXPECT_THROW(toy_facing_yaw(tree, {V3::Zero()}), std::invalid_argument);
}

TEST(ToyFacingYaw, TheTurnedFrontViewLooksAtTheToysFront) {
  const SkeletonTree tree = skeleton_template("humanoid");
  const double yaw = 2.0;
  const double got = toy_facing_yaw(tree, turned_by(facing_plus_z(tree), yaw));
  const V3 front(std::sin(yaw), 0, std::cos(yaw));
  const RenderView view = turned(front_view(), got);
  EXPECT_LT((view.direction + front).norm(), 1e-9);  // the camera looks at the toy's front
  EXPECT_LT((turned(side_view(), got).direction + Eigen::AngleAxisd(yaw, V3::UnitY()) * V3::UnitX()).norm(), 1e-9);
}

}  // namespace
