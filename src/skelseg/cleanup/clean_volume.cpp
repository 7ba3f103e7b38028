#include "skelseg/cleanup/clean_volume.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>

#include "skelseg/cleanup/classify_visibility.h"
#include "skelseg/cleanup/close_bottom.h"
#include "skelseg/cleanup/model_aligned_grid.h"
#include "skelseg/cleanup/remove_ground.h"
#include "skelseg/core/error.h"

namespace skelseg {

void CleanVolumeOptions::check() const {
  if (!(std::isfinite(ground_margin_voxels) && ground_margin_voxels >= 0)) {
    throw InputError("cleanup options", "ground_margin_voxels", "expected a finite value >= 0");
  }
  if (!(surface_epsilon_voxels > 0 && surface_epsilon_voxels < 0.5)) {
    throw InputError("cleanup options", "surface_epsilon_voxels", "expected a value in (0, 0.5)");
  }
  if (grain < 0) throw InputError("cleanup options", "grain", "expected a value >= 0");
}

namespace {

struct Tally {
  size_t artifacts = 0, unobserved = 0, solid = 0;
};

}  // namespace

CleanVolume clean_volume(const TsdfVolume& volume, const Eigen::Isometry3d& world_to_model,
                         const CleanVolumeOptions& options) {
  options.check();
  const VolumeGrid& g = volume.grid;
  const ModelAlignedGrid aligned = model_aligned_grid(g, world_to_model);
  if (volume.tsdf.size() != g.count() || volume.weight.size() != g.count() ||
      volume.color.size() != 3 * g.count() || volume.color_weight.size() != g.count()) {
    throw InternalError("clean_volume: volume arrays do not match the grid");
  }
  const float trunc = volume.truncation;
  const float eps = static_cast<float>(options.surface_epsilon_voxels * g.voxel_size);
  if (!(trunc > eps)) {
    throw InputError("tsdf volume", "truncation", "the truncation must exceed the surface epsilon");
  }

  RemoveGroundOptions ground_options;
  ground_options.margin_voxels = options.ground_margin_voxels;
  const GroundRemoval ground = remove_ground(volume, world_to_model, ground_options);
  ClassifyVisibilityOptions vis_options;
  vis_options.grain = options.grain;

  CleanVolume out;
  out.grid = g;
  out.truncation = trunc;
  out.cut_height = ground.cut_height;
  out.ground_layers = ground.ground_layers;
  out.solid = classify_visibility(volume, ground.ground_layers, vis_options);
  out.sdf.resize(g.count());

  const size_t slice = size_t(g.dims.x()) * g.dims.y();
  const size_t first = size_t(ground.ground_layers) * g.dims.x();  // first non-ground voxel of a slice
  auto body = [&](const tbb::blocked_range<int>& ks, Tally t) {
    for (int k = ks.begin(); k < ks.end(); ++k) {
      for (size_t v = k * slice + first, end = (k + 1) * slice; v < end; ++v) {
        const float d = volume.tsdf[v];
        const bool observed = volume.weight[v] > 0;
        if (out.solid[v]) {
          ++t.solid;
          if (observed && d < 0) {
            out.sdf[v] = std::min(d, -eps);
          } else {
            out.sdf[v] = -trunc;
            ++(observed ? t.artifacts : t.unobserved);
          }
        } else {
          if (observed && d < 0) throw InternalError("clean_volume: an occupied voxel was found visible");
          out.sdf[v] = observed ? std::max(d, eps) : trunc;
        }
      }
    }
    return t;
  };
  auto join = [](Tally a, const Tally& b) {
    a.artifacts += b.artifacts;
    a.unobserved += b.unobserved;
    a.solid += b.solid;
    return a;
  };
  const Tally tally =
      options.grain > 0
          ? tbb::parallel_reduce(tbb::blocked_range<int>(0, g.dims.z(), options.grain), Tally{}, body, join,
                                 tbb::simple_partitioner())
          : tbb::parallel_reduce(tbb::blocked_range<int>(0, g.dims.z()), Tally{}, body, join);

  out.counts.ground_removed = ground.removed;
  out.counts.ground_removed_occupied = ground.removed_occupied;
  out.counts.interior_artifacts_removed = tally.artifacts;
  out.counts.filled_unobserved = tally.unobserved;
  out.counts.filled = tally.artifacts + tally.unobserved;
  out.counts.solid = tally.solid;
  out.counts.bottom_cap = close_bottom(g, aligned, ground, out.solid, trunc, eps, out.sdf);
  return out;
}

}  // namespace skelseg
