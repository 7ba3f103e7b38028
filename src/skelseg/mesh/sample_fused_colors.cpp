#include "skelseg/mesh/sample_fused_colors.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <vector>

#include "skelseg/core/error.h"

namespace skelseg {

namespace {

// Which blocks of kBlock^3 voxels hold a coloured voxel: a vertex whose whole search cube
// lies in blocks without one gets the fallback at once. Those are the cut-sheet vertices
// deep in the solid (about 9k of the 266k-voxel toy's 174k), each of which searched all
// 343 voxels of its cube in vain: most of this function's time.
constexpr int kBlockShift = 2, kBlock = 1 << kBlockShift;

// Beside it, a bit per voxel: the searches test it (a quarter of a megabyte at 128^3,
// cache-resident) before they look a voxel's colour up.
struct ColouredBlocks {
  Eigen::Vector3i dims;  // blocks per axis
  std::vector<uint8_t> any;
  std::vector<uint64_t> bits;
  explicit ColouredBlocks(const VolumeGrid& grid)
      : dims(((grid.dims.array() + (kBlock - 1)) / kBlock).matrix()),
        any(size_t(dims.prod()), 0),
        bits((grid.count() + 63) / 64, 0) {}
  bool coloured(size_t voxel) const { return (bits[voxel >> 6] >> (voxel & 63)) & 1; }
  void mark(const VolumeGrid& grid, size_t voxel) {
    bits[voxel >> 6] |= uint64_t(1) << (voxel & 63);
    const size_t nx = size_t(grid.dims.x()), ny = size_t(grid.dims.y());
    const int i = int(voxel % nx), j = int((voxel / nx) % ny), k = int(voxel / (nx * ny));
    any[(size_t(k >> kBlockShift) * dims.y() + (j >> kBlockShift)) * dims.x() + (i >> kBlockShift)] = 1;
  }
  // Any coloured voxel in the voxel box lo..hi (inclusive, clamped to the grid)?
  bool any_in(Eigen::Vector3i lo, Eigen::Vector3i hi, const Eigen::Vector3i& grid_dims) const {
    lo = lo.cwiseMax(0);
    hi = hi.cwiseMin(grid_dims - Eigen::Vector3i::Ones());
    if ((lo.array() > hi.array()).any()) return false;
    for (int bk = lo.z() >> kBlockShift; bk <= hi.z() >> kBlockShift; ++bk)
      for (int bj = lo.y() >> kBlockShift; bj <= hi.y() >> kBlockShift; ++bj)
        for (int bi = lo.x() >> kBlockShift; bi <= hi.x() >> kBlockShift; ++bi)
          if (any[(size_t(bk) * dims.y() + bj) * dims.x() + bi]) return true;
    return false;
  }
};

// colour_at(dense index, rgb out) -> the voxel's colour weight (0: none); `blocks` marks
// every voxel of positive weight and the blocks holding one.
template <class ColourAt>
size_t sample_colors(const VolumeGrid& grid, ColourAt colour_at, const ColouredBlocks& blocks,
                     const Eigen::Isometry3d& world_to_model, Mesh& mesh, const SampleColorOptions& options) {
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
      uint8_t rgb[3] = {0, 0, 0};
      const double w = double(colour_at(idx, rgb)) * ((c & 1) ? f.x() : 1 - f.x()) *
                       ((c & 2) ? f.y() : 1 - f.y()) * ((c & 4) ? f.z() : 1 - f.z());
      if (!(w > 0)) continue;
      for (int ch = 0; ch < 3; ++ch) sum[ch] += w * rgb[ch];
      total += w;
    }
    if (total <= 0) {
      // The nearest coloured voxel (ties: the first in (k, j, i) scan order of the cube),
      // searched in shells of growing Chebyshev radius around the rounded position: a
      // voxel in shell s lies at least s - 0.5 from x, so the search stops once the best
      // is nearer than the next shell can be (cut-sheet vertices inside the solid all
      // come here; the whole cube cost more than the meshing).
      const Eigen::Vector3i centre = x.array().round().cast<int>();
      double best = 0;
      Eigen::Vector3i best_offset(0, 0, 0);
      auto earlier = [](const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
        return a.z() != b.z() ? a.z() < b.z() : a.y() != b.y() ? a.y() < b.y() : a.x() < b.x();
      };
      const int r = options.search_voxels;
      const Eigen::Vector3i reach = Eigen::Vector3i::Constant(r);
      const bool hopeless = !blocks.any_in(centre - reach, centre + reach, dims);
      for (int shell = 0; shell <= r && !hopeless; ++shell) {
        for (int dk = -shell; dk <= shell; ++dk)
          for (int dj = -shell; dj <= shell; ++dj) {
            const bool face = std::abs(dk) == shell || std::abs(dj) == shell;
            for (int di = -shell; di <= shell; di += face || shell == 0 ? 1 : 2 * shell) {
              const int i = centre.x() + di, j = centre.y() + dj, k = centre.z() + dk;
              if (!inside(i, j, k)) continue;
              const size_t idx = grid.index(i, j, k);
              if (!blocks.coloured(idx)) continue;
              uint8_t rgb[3] = {0, 0, 0};
              if (!(colour_at(idx, rgb) > 0)) continue;
              const double d = (Eigen::Vector3d(i, j, k) - x).squaredNorm();
              const Eigen::Vector3i offset(di, dj, dk);
              if (total > 0 && (d > best || (d == best && !earlier(offset, best_offset)))) continue;
              best = d;
              best_offset = offset;
              total = 1;
              for (int ch = 0; ch < 3; ++ch) sum[ch] = rgb[ch];
            }
          }
        if (total > 0 && best < (shell + 0.5) * (shell + 0.5)) break;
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

}  // namespace

size_t sample_fused_colors(const TsdfVolume& volume, const Eigen::Isometry3d& world_to_model, Mesh& mesh,
                           const SampleColorOptions& options) {
  if (volume.color.size() != 3 * volume.grid.count() || volume.color_weight.size() != volume.grid.count())
    throw InternalError("sample_fused_colors: the volume has no colour");
  auto colour_at = [&](size_t idx, uint8_t* rgb) {
    const float w = volume.color_weight[idx];
    if (w > 0)
      for (int ch = 0; ch < 3; ++ch) rgb[ch] = volume.color[3 * idx + ch];
    return w;
  };
  ColouredBlocks blocks(volume.grid);
  for (size_t idx = 0; idx < volume.color_weight.size(); ++idx)
    if (volume.color_weight[idx] > 0) blocks.mark(volume.grid, idx);
  return sample_colors(volume.grid, colour_at, blocks, world_to_model, mesh, options);
}

size_t sample_fused_colors(const SurfaceColors& colors, const Eigen::Isometry3d& world_to_model, Mesh& mesh,
                           const SampleColorOptions& options) {
  if (colors.color.size() != colors.voxel.size() || colors.weight.size() != colors.voxel.size())
    throw InternalError("sample_fused_colors: surface colours of mismatched sizes");
  // A dense map from voxel to entry (4 bytes a voxel, a few ms to build): the lookups
  // (8 per vertex, up to 343 for a cut-sheet vertex's nearest-colour search) then cost
  // what the TSDF's own arrays cost.
  std::vector<int32_t> entry_of(colors.grid.count(), -1);
  ColouredBlocks blocks(colors.grid);
  for (size_t e = 0; e < colors.voxel.size(); ++e) {
    entry_of[size_t(colors.voxel[e])] = int32_t(e);
    if (colors.weight[e] > 0) blocks.mark(colors.grid, size_t(colors.voxel[e]));
  }
  auto colour_at = [&](size_t idx, uint8_t* rgb) {
    const int32_t e = entry_of[idx];
    if (e < 0) return 0.0f;
    for (int ch = 0; ch < 3; ++ch) rgb[ch] = colors.color[size_t(e)][ch];
    return colors.weight[size_t(e)];
  };
  return sample_colors(colors.grid, colour_at, blocks, world_to_model, mesh, options);
}

}  // namespace skelseg
