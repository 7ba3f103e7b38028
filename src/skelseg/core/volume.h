// A regular voxel grid placed rigidly in the world, and the fused TSDF volume.
//
// Voxel (i, j, k) has its centre at grid_to_world * ((i+0.5, j+0.5, k+0.5) * voxel_size):
// grid-local coordinates are metric with the origin at the grid's minimum corner.
// Dense storage is x-fastest: index = (k * ny + j) * nx + i.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace skelseg {

struct VolumeGrid {
  Eigen::Isometry3d grid_to_world = Eigen::Isometry3d::Identity();
  double voxel_size = 0.25 / 128;               // m
  Eigen::Vector3i dims = Eigen::Vector3i(128, 128, 128);

  size_t count() const { return size_t(dims.x()) * dims.y() * dims.z(); }
  size_t index(int i, int j, int k) const {
    return (size_t(k) * dims.y() + j) * dims.x() + i;
  }
  Eigen::Vector3d voxel_center_local(int i, int j, int k) const {
    return Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5) * voxel_size;
  }
  Eigen::Vector3d voxel_center_world(int i, int j, int k) const {
    return grid_to_world * voxel_center_local(i, j, k);
  }
  // Continuous voxel coordinates of a world point (voxel centres at integers).
  Eigen::Vector3d world_to_voxel(const Eigen::Vector3d& p_world) const {
    return (grid_to_world.inverse() * p_world) / voxel_size - Eigen::Vector3d::Constant(0.5);
  }
  bool operator==(const VolumeGrid& o) const {
    return grid_to_world.matrix() == o.grid_to_world.matrix() && voxel_size == o.voxel_size &&
           dims == o.dims;
  }
};

// The result of fusion. tsdf is the truncated signed distance in metres, positive
// in front of the observed surface, clamped to [-truncation, +truncation];
// weight is the accumulated integration weight (0 = never observed, and then
// tsdf = +truncation); color is RGB, 3 bytes per voxel (0 where never coloured);
// color_weight is the weight of the colour's own running average (0 = never coloured),
// kept apart from weight because only observations near the surface carry its colour.
struct TsdfVolume {
  VolumeGrid grid;
  float truncation = 0.0f;      // m
  std::vector<float> tsdf;      // grid.count()
  std::vector<float> weight;    // grid.count()
  std::vector<uint8_t> color;   // 3 * grid.count(), RGB
  std::vector<float> color_weight;  // grid.count()

  void allocate(const VolumeGrid& g, float trunc) {
    grid = g;
    truncation = trunc;
    tsdf.assign(g.count(), trunc);
    weight.assign(g.count(), 0.0f);
    color.assign(3 * g.count(), 0);
    color_weight.assign(g.count(), 0.0f);
  }
};

}  // namespace skelseg
