// world_to_model: the ground plane maps to y = 0 with its normal to +Y, the origin
// under the nodes' centroid; the transform is rigid and right-handed.
#include <gtest/gtest.h>

#include <random>

#include "skelseg/skeleton/model_frame.h"

namespace {

using namespace skelseg;

TEST(WorldToModel, GroundToYZeroNormalToPlusYRigidRightHanded) {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> g(0, 1);
  for (int trial = 0; trial < 50; ++trial) {
    GroundPlane ground;
    ground.normal = Eigen::Vector3d{g(rng), g(rng), g(rng)}.normalized();
    ground.offset = 0.3 * g(rng);
    std::vector<Eigen::Vector3d> nodes;
    for (int i = 0; i < 5; ++i) nodes.push_back(0.2 * Eigen::Vector3d{g(rng), g(rng), g(rng)});
    const Eigen::Isometry3d m = world_to_model(ground, nodes);
    const Eigen::Matrix3d r = m.linear();
    EXPECT_NEAR((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
    EXPECT_NEAR((r * ground.normal - Eigen::Vector3d::UnitY()).norm(), 0, 1e-12);
    // Points on the plane land on y = 0; height above the plane is y.
    const Eigen::Vector3d on_plane = -ground.offset * ground.normal + 0.3 * ground.normal.unitOrthogonal();
    EXPECT_NEAR((m * on_plane).y(), 0, 1e-12);
    for (const auto& p : nodes) EXPECT_NEAR((m * p).y(), ground.signed_distance(p), 1e-12);
    // The origin lies under the nodes' centroid.
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : nodes) c += p / 5.0;
    const Eigen::Vector3d c_model = m * c;
    EXPECT_NEAR(c_model.x(), 0, 1e-12);
    EXPECT_NEAR(c_model.z(), 0, 1e-12);
  }
}

TEST(WorldToModel, XIsTheWorldAxisLeastAlignedWithUp) {
  GroundPlane ground;  // world z up, ground at z = -0.1
  ground.normal = Eigen::Vector3d::UnitZ();
  ground.offset = 0.1;
  const Eigen::Isometry3d m = world_to_model(ground, {{0.1, 0.2, 0.3}});
  EXPECT_NEAR((m.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX()).norm(), 0, 1e-12);
  EXPECT_NEAR((m.linear() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitY()).norm(), 0, 1e-12);
  EXPECT_NEAR((m.linear() * Eigen::Vector3d::UnitY() + Eigen::Vector3d::UnitZ()).norm(), 0, 1e-12);
  EXPECT_NEAR((m * Eigen::Vector3d(0.1, 0.2, 0.3) - Eigen::Vector3d(0, 0.4, 0)).norm(), 0, 1e-12);
}

}  // namespace
