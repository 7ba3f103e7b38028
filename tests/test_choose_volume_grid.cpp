// Choosing the fusion volume: from a scan's hint, from config, or centred on the cameras.
#include <gtest/gtest.h>

#include "skelseg/core/error.h"
#include "skelseg/fusion/choose_volume_grid.h"
#include "support/sphere_scene.h"

namespace skelseg {
namespace {

TEST(ChooseVolumeGrid, FromTheScansHint) {
  VolumeHint hint;
  hint.origin = Eigen::Vector3d(-0.125, -0.125, -0.02);
  hint.size = 0.25;
  hint.resolution = 128;
  const VolumeGrid g = choose_volume_grid(hint);
  EXPECT_EQ(g.dims, Eigen::Vector3i::Constant(128));
  EXPECT_DOUBLE_EQ(g.voxel_size, 0.25 / 128);
  EXPECT_TRUE(g.grid_to_world.linear().isIdentity(0));
  // The minimum corner is the origin; the last voxel's centre is half a voxel inside the far corner.
  EXPECT_NEAR((g.voxel_center_world(0, 0, 0) - (hint.origin + Eigen::Vector3d::Constant(0.125 / 128))).norm(), 0, 1e-15);
  EXPECT_NEAR((g.voxel_center_world(127, 127, 127) -
               (hint.origin + Eigen::Vector3d::Constant(0.25 - 0.125 / 128))).norm(), 0, 1e-15);
}

TEST(ChooseVolumeGrid, FromConfigWithOrigin) {
  VolumeConfig config;
  config.size_m = 0.3;
  config.resolution = 100;
  config.origin = Eigen::Vector3d(1, 2, 3);
  const VolumeGrid g = choose_volume_grid(config, {});  // no cameras needed
  EXPECT_EQ(g.dims, Eigen::Vector3i::Constant(100));
  EXPECT_DOUBLE_EQ(g.voxel_size, 0.003);
  EXPECT_EQ(g.grid_to_world.translation(), Eigen::Vector3d(1, 2, 3));
}

TEST(ChooseVolumeGrid, AutoCentreOnTheCamerasAxes) {
  const Eigen::Vector3d target(0.3, -0.2, 0.07);
  auto poses = testing::ring_cameras(12, 0.5, 0.35, target);
  // Two more rings at other heights, and a slightly mis-aimed camera: the least-squares
  // point moves a little but stays near the target.
  for (const auto& p : testing::ring_cameras(5, 0.4, 0.1, target)) poses.push_back(p);
  const Eigen::Vector3d exact = closest_point_to_optical_axes(poses);
  EXPECT_NEAR((exact - target).norm(), 0.0, 1e-12);

  const VolumeGrid g = choose_volume_grid(VolumeConfig{}, poses);
  EXPECT_EQ(g.dims, Eigen::Vector3i::Constant(128));
  const Eigen::Vector3d centre = g.grid_to_world * Eigen::Vector3d::Constant(0.125);
  EXPECT_NEAR((centre - target).norm(), 0.0, 1e-12);

  poses.push_back(testing::look_at(target + Eigen::Vector3d(0, 0.5, 0.2), target + Eigen::Vector3d(0.02, 0, 0)));
  EXPECT_LT((closest_point_to_optical_axes(poses) - target).norm(), 0.01);
}

TEST(ChooseVolumeGrid, UndefinedCentresAreInputErrors) {
  EXPECT_THROW(closest_point_to_optical_axes({}), InputError);
  // One camera, or cameras all looking the same way: the point slides along the axes.
  const auto one = testing::ring_cameras(1);
  EXPECT_THROW(closest_point_to_optical_axes(one), InputError);
  std::vector<Eigen::Isometry3d> parallel;
  for (int i = 0; i < 5; ++i) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.translation() = Eigen::Vector3d(0.1 * i, 0, 0);
    parallel.push_back(p);
  }
  EXPECT_THROW(choose_volume_grid(VolumeConfig{}, parallel), InputError);
  // Cameras looking outwards from a ring: the axes meet behind them.
  auto outward = testing::ring_cameras(8);
  for (auto& p : outward) p.linear() = p.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY());
  try {
    closest_point_to_optical_axes(outward, "scan.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "scan.json");
    EXPECT_NE(std::string(e.what()).find("behind"), std::string::npos) << e.what();
  }
}

TEST(ChooseVolumeGrid, BadSizesAreInputErrors) {
  VolumeHint hint;
  hint.size = -0.25;
  try {
    choose_volume_grid(hint, "scan.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "/volume/size");
  }
  hint.size = 0.25;
  hint.resolution = 0;
  EXPECT_THROW(choose_volume_grid(hint), InputError);
  VolumeConfig config;
  config.resolution = 5000;
  config.origin = Eigen::Vector3d::Zero();
  EXPECT_THROW(choose_volume_grid(config, {}), InputError);
}

}  // namespace
}  // namespace skelseg
