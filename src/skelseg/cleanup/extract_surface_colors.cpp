#include "skelseg/cleanup/extract_surface_colors.h"

#include <algorithm>
#include <stdexcept>

namespace skelseg {

namespace {

// Max-filter of a 0/1 mask along one axis by r (a box dilation, separable).
void dilate_axis(std::vector<uint8_t>& mask, const Eigen::Vector3i& dims, int axis, int r) {
  const int n = dims[axis];
  const int64_t stride = axis == 0 ? 1 : axis == 1 ? int64_t(dims.x()) : int64_t(dims.x()) * dims.y();
  const int a1 = axis == 0 ? 1 : 0, a2 = axis == 2 ? 1 : 2;
  std::vector<uint8_t> line(static_cast<size_t>(n));
  for (int q = 0; q < dims[a2]; ++q)
    for (int p = 0; p < dims[a1]; ++p) {
      Eigen::Vector3i c(0, 0, 0);
      c[a1] = p;
      c[a2] = q;
      const int64_t base = c.x() + int64_t(dims.x()) * (c.y() + int64_t(dims.y()) * c.z());
      for (int t = 0; t < n; ++t) line[size_t(t)] = mask[size_t(base + t * stride)];
      int last = -(r + 1);  // last set position seen
      for (int t = 0; t < n; ++t) {  // forward: set if a set voxel lies within r before
        if (line[size_t(t)]) last = t;
        if (t - last <= r) mask[size_t(base + t * stride)] = 1;
      }
      last = n + r + 1;
      for (int t = n - 1; t >= 0; --t) {  // backward: within r after
        if (line[size_t(t)]) last = t;
        if (last - t <= r) mask[size_t(base + t * stride)] = 1;
      }
    }
}

}  // namespace

SurfaceColors extract_surface_colors(const TsdfVolume& volume, const CleanVolume& clean,
                                     const SurfaceColorsOptions& options) {
  const VolumeGrid& grid = clean.grid;
  if (!(volume.grid == grid)) throw std::invalid_argument("extract_surface_colors: the volumes' grids differ");
  const size_t count = grid.count();
  if (volume.tsdf.size() != count || volume.weight.size() != count || volume.color.size() != 3 * count ||
      volume.color_weight.size() != count || clean.solid.size() != count)
    throw std::invalid_argument("extract_surface_colors: volume sizes do not match the grid");
  if (options.band_voxels < 1) throw std::invalid_argument("extract_surface_colors: band_voxels must be >= 1");
  const Eigen::Vector3i& d = grid.dims;
  SurfaceColors out;
  out.grid = grid;

  std::vector<uint8_t> near(count, 0);
  for (int k = 0; k < d.z(); ++k)
    for (int j = 0; j < d.y(); ++j)
      for (int i = 0; i < d.x(); ++i) {
        const size_t v = grid.index(i, j, k);
        const uint8_t s = clean.solid[v];
        const bool differs = (i + 1 < d.x() && clean.solid[grid.index(i + 1, j, k)] != s) ||
                             (j + 1 < d.y() && clean.solid[grid.index(i, j + 1, k)] != s) ||
                             (k + 1 < d.z() && clean.solid[grid.index(i, j, k + 1)] != s);
        if (!differs) continue;
        near[v] = 1;  // both voxels of a differing pair are surface voxels
        if (i + 1 < d.x() && clean.solid[grid.index(i + 1, j, k)] != s) near[grid.index(i + 1, j, k)] = 1;
        if (j + 1 < d.y() && clean.solid[grid.index(i, j + 1, k)] != s) near[grid.index(i, j + 1, k)] = 1;
        if (k + 1 < d.z() && clean.solid[grid.index(i, j, k + 1)] != s) near[grid.index(i, j, k + 1)] = 1;
      }
  for (int axis = 0; axis < 3; ++axis) dilate_axis(near, d, axis, options.band_voxels);

  for (int k = 0; k < d.z(); ++k)
    for (int j = 0; j < d.y(); ++j)
      for (int i = 0; i < d.x(); ++i) {
        const size_t v = grid.index(i, j, k);
        if (near[v] && volume.color_weight[v] > 0) {
          out.voxel.push_back(int32_t(v));
          out.color.push_back({volume.color[3 * v], volume.color[3 * v + 1], volume.color[3 * v + 2]});
          out.weight.push_back(volume.color_weight[v]);
        }
        const bool observed = volume.weight[v] > 0;
        if (j < clean.ground_layers && observed && volume.tsdf[v] < 0) out.ground_observed.push_back(int32_t(v));
        if (clean.solid[v] && observed && volume.tsdf[v] >= 0) out.filled_observed_free.push_back(int32_t(v));
      }
  return out;
}

}  // namespace skelseg
