// Bone seeds against a brute-force test of every solid voxel's centre (also on a rotated,
// translated grid, so world <-> voxel mapping is exercised), the nearest-voxel fallback,
// and estimated node radii against the analytic radii of a sphere and a cylinder.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "distance_solids.h"
#include "skelseg/distance/bone_seeds.h"
#include "skelseg/distance/estimate_node_radius.h"

namespace {

using namespace skelseg;
using skelseg::testing::make_grid;
using skelseg::testing::make_mask;

VolumeGrid rotated_grid(int n, double h) {
  VolumeGrid g = make_grid(n, n, n, h);
  g.grid_to_world = Eigen::Translation3d(0.3, -0.1, 0.05) *
                    Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  return g;
}

// A solid sphere of radius r (voxels) centred at (cx, cy, cz) (voxel coordinates).
std::vector<uint8_t> ball(const VolumeGrid& g, Eigen::Vector3d c, double r) {
  return make_mask(g, [&](int i, int j, int k) { return (Eigen::Vector3d(i, j, k) - c).norm() < r; });
}

TEST(BoneSeeds, AreExactlyTheSolidVoxelsInsideTheShape) {
  const VolumeGrid g = rotated_grid(40, 0.003);
  // A slab-like solid: half the grid (j < 22) so the shape crosses its boundary.
  const SolidIndex idx = make_solid_index(g, make_mask(g, [](int, int j, int) { return j < 22; }));
  auto world = [&](double i, double j, double k) {
    return Eigen::Vector3d(g.grid_to_world * (Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5) * g.voxel_size));
  };
  const BoneShape shape(world(8.2, 15.1, 20.3), 4.1 * g.voxel_size, world(30.7, 24.4, 18.0),
                        6.3 * g.voxel_size);
  const BoneSeeds seeds = bone_seeds(idx, shape);
  std::vector<int32_t> brute;
  for (int32_t s = 0; s < idx.size(); ++s)
    if (shape.contains(idx.center_world(s))) brute.push_back(s);
  EXPECT_FALSE(seeds.fallback);
  EXPECT_GT(brute.size(), 300u);
  EXPECT_EQ(seeds.voxels, brute);
}

TEST(BoneSeeds, ShapeOutsideTheSolidFallsBackToTheNearestVoxel) {
  const VolumeGrid g = make_grid(30, 30, 30, 0.002);
  const SolidIndex idx = make_solid_index(g, ball(g, {10, 10, 10}, 5));
  auto world = [&](double i, double j, double k) -> Eigen::Vector3d {
    return g.voxel_center_world(0, 0, 0) + Eigen::Vector3d(i, j, k) * g.voxel_size;
  };
  // A thin bone from (25,10,10) to (29,10,10): the nearest solid voxel is the ball's +x tip.
  const BoneShape shape(world(25, 10, 10), 0.5 * g.voxel_size, world(29, 10, 10), 0.5 * g.voxel_size);
  const BoneSeeds seeds = bone_seeds(idx, shape);
  EXPECT_TRUE(seeds.fallback);
  ASSERT_EQ(seeds.voxels.size(), 1u);
  EXPECT_EQ(idx.voxel(seeds.voxels[0]), Eigen::Vector3i(14, 10, 10));
  EXPECT_TRUE(bone_seeds(make_solid_index(g, std::vector<uint8_t>(g.count(), 0)), shape).voxels.empty());
}

TEST(EstimateNodeRadius, SphereAndCylinderRadiiWithinHalfAVoxel) {
  const double h = 0.002;
  const VolumeGrid g = rotated_grid(48, h);
  auto world = [&](const Eigen::Vector3d& v) {
    return Eigen::Vector3d(g.grid_to_world * ((v + Eigen::Vector3d::Constant(0.5)) * h));
  };
  for (const double r : {4.3, 9.7, 15.2}) {
    const Eigen::Vector3d c(23.3, 24.1, 22.8);
    const auto mask = ball(g, c, r);
    const double est = estimate_node_radius(g, mask, world(c));
    EXPECT_NEAR(est / h, r, 0.5) << "sphere of radius " << r << " voxels";
  }
  // A cylinder along a tilted axis; nodes on its axis, away from its ends.
  const Eigen::Vector3d a(5.2, 8.1, 10.4), dir = Eigen::Vector3d(3, 1, 0.5).normalized();
  for (const double r : {3.6, 7.4}) {
    const auto mask = make_mask(g, [&](int i, int j, int k) {
      const Eigen::Vector3d q = Eigen::Vector3d(i, j, k) - a;
      const double t = q.dot(dir);
      return t > 0 && t < 40 && (q - t * dir).norm() < r;
    });
    for (const double t : {15.0, 22.5}) {
      const double est = estimate_node_radius(g, mask, world(a + t * dir));
      EXPECT_NEAR(est / h, r, 0.5) << "cylinder of radius " << r << " at t=" << t;
    }
  }
  // Outside the solid: the minimum radius; nothing non-solid in reach: the search limit.
  const auto mask = ball(g, {23, 23, 23}, 6);
  EXPECT_DOUBLE_EQ(estimate_node_radius(g, mask, world({40, 40, 40})), 0.5 * h);
  const std::vector<uint8_t> full(g.count(), 1);
  NodeRadiusOptions o;
  o.max_search_m = 5 * h;
  EXPECT_DOUBLE_EQ(estimate_node_radius(g, full, world({23, 23, 23}), o), 5 * h);
  EXPECT_THROW(estimate_node_radius(g, std::vector<uint8_t>(3, 1), world({0, 0, 0})),
               std::invalid_argument);
}

}  // namespace
