// sample_fused_colors against a hand-made colour volume: trilinear by colour weight
// (never-coloured voxels add nothing), the nearest coloured voxel when none of the 8
// around a vertex is coloured, the fallback beyond the search radius, positions mapped
// from the model frame through world_to_model; and against a brute-force search over
// sparse random colours (the search skips empty blocks of the grid: it must not change a
// colour).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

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

// The whole search cube scanned: the least squared distance, ties to the first offset in
// (k, j, i) order; the 8 voxels around the vertex blended first, as the header says.
std::array<uint8_t, 3> brute_force_colour(const TsdfVolume& v, const Eigen::Vector3d& x, int r, bool* fallback) {
  const Eigen::Vector3i& dims = v.grid.dims;
  auto inside = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < dims.x() && j < dims.y() && k < dims.z();
  };
  const Eigen::Vector3i base = x.array().floor().cast<int>();
  const Eigen::Vector3d f = x - base.cast<double>();
  double sum[3] = {0, 0, 0}, total = 0;
  for (int c = 0; c < 8; ++c) {
    const int i = base.x() + (c & 1), j = base.y() + ((c >> 1) & 1), k = base.z() + ((c >> 2) & 1);
    if (!inside(i, j, k)) continue;
    const size_t idx = v.grid.index(i, j, k);
    const double w = double(v.color_weight[idx]) * ((c & 1) ? f.x() : 1 - f.x()) * ((c & 2) ? f.y() : 1 - f.y()) *
                     ((c & 4) ? f.z() : 1 - f.z());
    if (!(w > 0)) continue;
    for (int ch = 0; ch < 3; ++ch) sum[ch] += w * v.color[3 * idx + ch];
    total += w;
  }
  *fallback = false;
  if (total > 0) {
    std::array<uint8_t, 3> out;
    for (int ch = 0; ch < 3; ++ch) out[ch] = uint8_t(std::lround(std::clamp(sum[ch] / total, 0.0, 255.0)));
    return out;
  }
  const Eigen::Vector3i centre = x.array().round().cast<int>();
  double best = INFINITY;
  std::array<uint8_t, 3> out = {0, 0, 0};
  for (int dk = -r; dk <= r; ++dk)
    for (int dj = -r; dj <= r; ++dj)
      for (int di = -r; di <= r; ++di) {
        const int i = centre.x() + di, j = centre.y() + dj, k = centre.z() + dk;
        if (!inside(i, j, k)) continue;
        const size_t idx = v.grid.index(i, j, k);
        if (!(v.color_weight[idx] > 0)) continue;
        const double d = (Eigen::Vector3d(i, j, k) - x).squaredNorm();
        if (!(d < best)) continue;  // scan order is (k, j, i): the first of equals stays
        best = d;
        for (int ch = 0; ch < 3; ++ch) out[ch] = v.color[3 * idx + ch];
      }
  *fallback = !std::isfinite(best);
  return out;
}

TEST(SampleFusedColors, SparseRandomColoursMatchABruteForceSearch) {
  VolumeGrid grid;
  grid.dims = Eigen::Vector3i(23, 18, 21);  // not multiples of the search's 4-voxel blocks
  grid.voxel_size = 0.01;
  grid.grid_to_world.setIdentity();
  TsdfVolume v;
  v.allocate(grid, 0.03f);
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> byte(0, 255);
  // A few clusters and some lone voxels: most of the grid is far from any colour.
  for (int n = 0; n < 60; ++n) {
    const int i = std::uniform_int_distribution<int>(0, 22)(rng), j = std::uniform_int_distribution<int>(0, 17)(rng),
              k = std::uniform_int_distribution<int>(0, 20)(rng);
    paint(v, i, j, k, uint8_t(byte(rng)), uint8_t(byte(rng)), uint8_t(byte(rng)), 0.5f + float(n % 3));
  }
  Mesh mesh;
  std::uniform_real_distribution<double> coord(-2.0, 24.0);  // some beyond the grid
  for (int n = 0; n < 4000; ++n) {
    Eigen::Vector3d x(coord(rng), coord(rng), coord(rng));
    if (n % 4 == 0) x = x.array().round();  // on voxel centres: distance ties
    mesh.positions.push_back((grid.grid_to_world * (0.01 * (x + Eigen::Vector3d::Constant(0.5)))).cast<float>());
  }
  const int radius = SampleColorOptions{}.search_voxels;
  const size_t fallbacks = sample_fused_colors(v, Eigen::Isometry3d::Identity(), mesh);
  size_t expected_fallbacks = 0;
  for (size_t n = 0; n < mesh.positions.size(); ++n) {
    // The position as the function sees it (float model coordinates back to voxels).
    const Eigen::Vector3d x = grid.world_to_voxel(mesh.positions[n].cast<double>());
    bool fallback = false;
    const std::array<uint8_t, 3> expected = brute_force_colour(v, x, radius, &fallback);
    if (fallback) {
      ++expected_fallbacks;
      EXPECT_EQ(mesh.colors[n], SampleColorOptions{}.fallback) << "vertex " << n;
    } else {
      EXPECT_EQ(mesh.colors[n], expected) << "vertex " << n << " at " << x.transpose();
    }
  }
  EXPECT_EQ(fallbacks, expected_fallbacks);
  EXPECT_GT(expected_fallbacks, 500u);                       // many vertices far from any colour
  EXPECT_LT(expected_fallbacks, mesh.positions.size() - 500);  // and many near one
}

}  // namespace
