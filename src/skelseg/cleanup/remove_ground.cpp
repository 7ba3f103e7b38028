#include "skelseg/cleanup/remove_ground.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>

#include "skelseg/cleanup/model_aligned_grid.h"
#include "skelseg/core/error.h"

namespace skelseg {

GroundRemoval remove_ground(const TsdfVolume& volume, const Eigen::Isometry3d& world_to_model,
                            const RemoveGroundOptions& options) {
  if (!(std::isfinite(options.margin_voxels) && options.margin_voxels >= 0)) {
    throw InputError("cleanup options", "ground_margin_voxels", "expected a finite value >= 0");
  }
  const VolumeGrid& g = volume.grid;
  const ModelAlignedGrid aligned = model_aligned_grid(g, world_to_model);
  GroundRemoval r;
  r.cut_height = options.margin_voxels * g.voxel_size;
  // Layer j is ground when bottom_y + (j + 0.5) vs <= h, "at" with a 1e-9 voxel slack
  // so that a centre exactly on the cut does not depend on rounding.
  const double h = r.cut_height + 1e-9 * g.voxel_size;
  const double last = std::floor((h - aligned.bottom_y) / g.voxel_size - 0.5);
  r.ground_layers = static_cast<int>(std::clamp(last + 1.0, 0.0, static_cast<double>(g.dims.y())));
  // Guard the floor() against rounding: the definition is the layer's own centre.
  while (r.ground_layers < g.dims.y() && aligned.layer_y(r.ground_layers) <= h) ++r.ground_layers;
  while (r.ground_layers > 0 && aligned.layer_y(r.ground_layers - 1) > h) --r.ground_layers;

  const size_t nx = g.dims.x(), ny = g.dims.y();
  r.removed = size_t(r.ground_layers) * nx * size_t(g.dims.z());
  if (volume.tsdf.size() != g.count() || volume.weight.size() != g.count()) {
    throw InternalError("remove_ground: volume arrays do not match the grid");
  }
  r.removed_occupied = tbb::parallel_reduce(
      tbb::blocked_range<int>(0, g.dims.z()), size_t(0),
      [&](const tbb::blocked_range<int>& ks, size_t n) {
        for (int k = ks.begin(); k < ks.end(); ++k) {
          const size_t begin = size_t(k) * ny * nx, end = begin + size_t(r.ground_layers) * nx;
          for (size_t v = begin; v < end; ++v) n += (volume.weight[v] > 0 && volume.tsdf[v] < 0) ? 1 : 0;
        }
        return n;
      },
      [](size_t a, size_t b) { return a + b; });
  return r;
}

}  // namespace skelseg
