// sample_fused_colors against a hand-made colour volume: trilinear by colour weight
// (never-coloured voxels add nothing), the nearest coloured voxel when none of the 8
// around a vertex is coloured, the fallback beyond the search radius, positions mapped
// from the model frame through world_to_model.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "skelseg/mesh/sample_fused_colors.h"

namespace {

using namespace skelseg;

TsdfVolume colour_volume() {
  VolumeGrid grid;
  grid.dims = Eigen::Vector3i(12, 12, 12);
  grid.voxel_size = 0.01;
  grid.grid_to_world.setIdentity();
  grid.grid_to_world.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  grid.grid_to_world.translation() = Eigen::Vector3d(1.0, 2.0, 3.0);
  TsdfVolume v;
  v.allocate(grid, 0.03f);
  return v;
}

void paint(TsdfVolume& v, int i, int j, int k, uint8_t r, uint8_t g, uint8_t b, float w) {
  const size_t idx = v.grid.index(i, j, k);
  v.color[3 * idx] = r, v.color[3 * idx + 1] = g, v.color[3 * idx + 2] = b;
  v.color_weight[idx] = w;
}

TEST(SampleFusedColors, BlendsByColourWeightAndSkipsUncolouredVoxels) {
  TsdfVolume v = colour_volume();
  // Halfway between voxel (4,4,4) and (5,4,4): red with weight 1, blue with weight 3.
  paint(v, 4, 4, 4, 200, 0, 0, 1.0f);
  paint(v, 5, 4, 4, 0, 0, 200, 3.0f);
  // (4,5,4) is black but never coloured: weight 0, must not darken anything.
  Eigen::Isometry3d world_to_model = Eigen::Isometry3d::Identity();
  world_to_model.translation() = Eigen::Vector3d(-0.5, 0.1, 0.2);
  Mesh mesh;
  const Eigen::Vector3d world = v.grid.grid_to_world * (Eigen::Vector3d(4.5 + 0.5, 4.0 + 0.5, 4.0 + 0.5) * 0.01);
  mesh.positions.push_back((world_to_model * world).cast<float>());
  EXPECT_EQ(sample_fused_colors(v, world_to_model, mesh), 0u);
  EXPECT_EQ(mesh.colors[0][0], 50);   // 200 * 1/4
  EXPECT_EQ(mesh.colors[0][1], 0);
  EXPECT_EQ(mesh.colors[0][2], 150);  // 200 * 3/4
}

TEST(SampleFusedColors, NearestColouredVoxelThenFallback) {
  TsdfVolume v = colour_volume();
  paint(v, 8, 4, 4, 10, 20, 30, 1.0f);
  paint(v, 9, 4, 4, 90, 90, 90, 1.0f);  // farther: not chosen
  const Eigen::Isometry3d identity = Eigen::Isometry3d::Identity();
  Mesh mesh;
  auto at = [&](double i, double j, double k) {
    const Eigen::Vector3d local(0.01 * (i + 0.5), 0.01 * (j + 0.5), 0.01 * (k + 0.5));
    const Eigen::Vector3d world = v.grid.grid_to_world * local;
    return Eigen::Vector3f(float(world.x()), float(world.y()), float(world.z()));
  };
  mesh.positions = {at(6.0, 4.0, 4.0), at(1.0, 1.0, 1.0)};  // 2 voxels from (8,4,4); far from all
  SampleColorOptions options;
  options.fallback = {7, 8, 9};
  EXPECT_EQ(sample_fused_colors(v, identity, mesh, options), 1u);
  const std::array<uint8_t, 3> nearest = {10, 20, 30}, fallback = {7, 8, 9};
  EXPECT_EQ(mesh.colors[0], nearest);
  EXPECT_EQ(mesh.colors[1], fallback);
}

}  // namespace
