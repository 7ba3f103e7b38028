// The model-aligned fusion grid: its axes are the model's, the ground sits a whole
// number of voxels above its bottom, it holds the skeleton, and a node outside it is
// an error naming that node.
#include "skelseg/skeleton/choose_model_grid.h"

#include <gtest/gtest.h>

#include <cmath>

#include "support/testing.h"

using namespace skelseg;

namespace {

Eigen::Isometry3d tilted_world_to_model() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  return t;
}

struct Nodes {
  std::vector<Eigen::Vector3d> world;
  std::vector<double> radii;
  std::vector<std::string> names, sources;
};

Nodes toy_nodes(const Eigen::Isometry3d& w2m, double top_y) {
  Nodes n;
  Eigen::Isometry3d m2w = w2m.inverse();
  const std::vector<Eigen::Vector3d> model = {{0.01, 0.05, 0.0}, {0.0, top_y, 0.01}, {-0.05, 0.08, 0.02}};
  for (size_t i = 0; i < model.size(); ++i) {
    n.world.push_back(m2w * model[i]);
    n.radii.push_back(0.02);
    n.names.push_back("n" + std::to_string(i));
    n.sources.push_back("ann.json:/skeleton/nodes/n" + std::to_string(i));
  }
  return n;
}

TEST(ChooseModelGrid, AlignedWithModelAndHoldsTheSkeleton) {
  const Eigen::Isometry3d w2m = tilted_world_to_model();
  Nodes n = toy_nodes(w2m, 0.15);
  ModelGridOptions o;
  ModelFrame f = choose_model_grid(w2m, n.world, n.radii, n.names, n.sources, o);
  EXPECT_EQ(f.grid.dims, Eigen::Vector3i(128, 128, 128));
  EXPECT_NEAR(f.grid.voxel_size, 0.25 / 128, 1e-15);
  // Grid axes are the model axes: grid y is up.
  Eigen::Matrix3d r = (w2m * f.grid.grid_to_world).linear();
  EXPECT_LT((r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  // The bottom is 3 voxels under the ground: layer 3 starts exactly on the ground.
  Eigen::Vector3d corner_model = w2m * f.grid.grid_to_world.translation();
  EXPECT_NEAR(corner_model.y(), -3 * f.grid.voxel_size, 1e-12);
  // Every node's sphere lies inside the cube.
  for (size_t i = 0; i < n.world.size(); ++i) {
    Eigen::Vector3d v = f.grid.world_to_voxel(n.world[i]);
    double r_vox = n.radii[i] / f.grid.voxel_size;
    for (int a = 0; a < 3; ++a) {
      EXPECT_GT(v[a] - r_vox, -0.5);
      EXPECT_LT(v[a] + r_vox, f.grid.dims[a] - 0.5);
    }
  }
}

TEST(ChooseModelGrid, NodeOutsideTheVolumeIsAnErrorNamingIt) {
  const Eigen::Isometry3d w2m = tilted_world_to_model();
  Nodes n = toy_nodes(w2m, 0.40);  // node n1 stands 40 cm above the ground: above a 25 cm cube
  std::string e = skelseg::testing::error_of(
      [&] { choose_model_grid(w2m, n.world, n.radii, n.names, n.sources, ModelGridOptions{}); });
  EXPECT_NE(e.find("ann.json:/skeleton/nodes/n1:"), std::string::npos) << e;
  EXPECT_NE(e.find("node n1"), std::string::npos) << e;
  EXPECT_NE(e.find("outside"), std::string::npos) << e;
  // A larger volume holds it.
  ModelGridOptions big;
  big.size_m = 0.5;
  EXPECT_NO_THROW(choose_model_grid(w2m, n.world, n.radii, n.names, n.sources, big));
}

}  // namespace
