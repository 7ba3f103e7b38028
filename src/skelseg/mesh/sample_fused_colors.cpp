#include "skelseg/mesh/sample_fused_colors.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "skelseg/core/error.h"

namespace skelseg {

size_t sample_fused_colors(const TsdfVolume& volume, const Eigen::Isometry3d& world_to_model, Mesh& mesh,
                           const SampleColorOptions& options) {
  const VolumeGrid& grid = volume.grid;
  if (volume.color.size() != 3 * grid.count() || volume.color_weight.size() != grid.count())
    throw InternalError("sample_fused_colors: the volume has no colour");
  const Eigen::Isometry3d model_to_world = world_to_model.inverse();
  const Eigen::Vector3i& dims = grid.dims;
  auto inside = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < dims.x() && j < dims.y() && k < dims.z();
  };
  mesh.colors.resize(mesh.positions.size());
  std::atomic<size_t> fallbacks{0};
  tbb::parallel_for(size_t(0), mesh.positions.size(), [&](size_t v) {
    const Eigen::Vector3d x = grid.world_to_voxel(model_to_world * mesh.positions[v].cast<double>());
    const Eigen::Vector3i base = x.array().floor().cast<int>();
    const Eigen::Vector3d f = x - base.cast<double>();
    double sum[3] = {0, 0, 0}, total = 0;
    for (int c = 0; c < 8; ++c) {
      const int i = base.x() + (c & 1), j = base.y() + ((c >> 1) & 1), k = base.z() + ((c >> 2) & 1);
      if (!inside(i, j, k)) continue;
      const size_t idx = grid.index(i, j, k);
      const double w = double(volume.color_weight[idx]) * ((c & 1) ? f.x() : 1 - f.x()) *
                       ((c & 2) ? f.y() : 1 - f.y()) * ((c & 4) ? f.z() : 1 - f.z());
      if (!(w > 0)) continue;
      for (int ch = 0; ch < 3; ++ch) sum[ch] += w * volume.color[3 * idx + ch];
      total += w;
    }
    if (total <= 0) {
      const Eigen::Vector3i centre = x.array().round().cast<int>();
      double best = 0;
      const int r = options.search_voxels;
      for (int dk = -r; dk <= r; ++dk)
        for (int dj = -r; dj <= r; ++dj)
          for (int di = -r; di <= r; ++di) {
            const int i = centre.x() + di, j = centre.y() + dj, k = centre.z() + dk;
            if (!inside(i, j, k)) continue;
            const size_t idx = grid.index(i, j, k);
            if (!(volume.color_weight[idx] > 0)) continue;
            const double d = (Eigen::Vector3d(i, j, k) - x).squaredNorm();
            if (total > 0 && d >= best) continue;
            best = d;
            total = 1;
            for (int ch = 0; ch < 3; ++ch) sum[ch] = volume.color[3 * idx + ch];
          }
    }
    if (total <= 0) {
      mesh.colors[v] = options.fallback;
      fallbacks.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    for (int ch = 0; ch < 3; ++ch)
      mesh.colors[v][ch] = uint8_t(std::lround(std::clamp(sum[ch] / total, 0.0, 255.0)));
  });
  return fallbacks.load();
}

}  // namespace skelseg
