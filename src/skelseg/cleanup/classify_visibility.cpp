#include "skelseg/cleanup/classify_visibility.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include "skelseg/core/error.h"

namespace skelseg {

namespace {

template <class Body>
void for_range(int begin, int end, int grain, const Body& body) {
  if (begin >= end) return;
  if (grain > 0) {
    tbb::parallel_for(tbb::blocked_range<int>(begin, end, grain), body, tbb::simple_partitioner());
  } else {
    tbb::parallel_for(tbb::blocked_range<int>(begin, end), body);
  }
}

}  // namespace

std::vector<uint8_t> classify_visibility(const TsdfVolume& volume, int ground_layers,
                                         const ClassifyVisibilityOptions& options) {
  const VolumeGrid& g = volume.grid;
  if (volume.tsdf.size() != g.count() || volume.weight.size() != g.count()) {
    throw InternalError("classify_visibility: volume arrays do not match the grid");
  }
  const int nx = g.dims.x(), ny = g.dims.y(), nz = g.dims.z();
  const int g0 = std::clamp(ground_layers, 0, ny);
  const size_t row = size_t(nx), slice = size_t(nx) * ny;
  const int grain = std::max(0, options.grain);

  // state: bit 0 = occupied, bit 1 = visible (exterior). Ground layers stay 0 here:
  // transparent; they are made exterior at the end.
  std::vector<uint8_t> state(g.count(), 0);
  constexpr uint8_t kOccupied = 1, kVisible = 2;
  for_range(0, nz, grain, [&](const tbb::blocked_range<int>& ks) {
    for (int k = ks.begin(); k < ks.end(); ++k) {
      for (size_t v = k * slice + g0 * row, end = (k + 1) * slice; v < end; ++v) {
        state[v] = (volume.weight[v] > 0 && volume.tsdf[v] < 0) ? kOccupied : 0;
      }
    }
  });

  // +x and -x: walk each row from both ends up to its first occupied voxel.
  for_range(0, nz * ny, grain, [&](const tbb::blocked_range<int>& rows) {
    for (int r = rows.begin(); r < rows.end(); ++r) {
      uint8_t* s = state.data() + size_t(r) * row;
      for (int i = 0; i < nx && !(s[i] & kOccupied); ++i) s[i] |= kVisible;
      for (int i = nx - 1; i >= 0 && !(s[i] & kOccupied); --i) s[i] |= kVisible;
    }
  });

  // +z and -z: per layer j, march whole x-rows along k, one "blocked" flag per column.
  for_range(0, ny, grain, [&](const tbb::blocked_range<int>& js) {
    std::vector<uint8_t> blocked(nx);
    for (int j = js.begin(); j < js.end(); ++j) {
      for (int pass = 0; pass < 2; ++pass) {
        std::fill(blocked.begin(), blocked.end(), 0);
        for (int step = 0; step < nz; ++step) {
          const int k = pass == 0 ? step : nz - 1 - step;
          uint8_t* s = state.data() + k * slice + size_t(j) * row;
          for (int i = 0; i < nx; ++i) {
            blocked[i] |= s[i] & kOccupied;
            s[i] |= blocked[i] ? 0 : kVisible;
          }
        }
      }
    }
  });

  // -y: per slice k, march x-rows down from the top layer.
  for_range(0, nz, grain, [&](const tbb::blocked_range<int>& ks) {
    std::vector<uint8_t> blocked(nx);
    for (int k = ks.begin(); k < ks.end(); ++k) {
      std::fill(blocked.begin(), blocked.end(), 0);
      for (int j = ny - 1; j >= 0; --j) {
        uint8_t* s = state.data() + k * slice + size_t(j) * row;
        for (int i = 0; i < nx; ++i) {
          blocked[i] |= s[i] & kOccupied;
          s[i] |= blocked[i] ? 0 : kVisible;
        }
      }
    }
  });

  // solid = not visible and not ground (reusing the buffer).
  for_range(0, nz, grain, [&](const tbb::blocked_range<int>& ks) {
    for (int k = ks.begin(); k < ks.end(); ++k) {
      uint8_t* s = state.data() + k * slice;
      for (size_t v = 0; v < size_t(g0) * row; ++v) s[v] = 0;
      for (size_t v = size_t(g0) * row; v < slice; ++v) s[v] = (s[v] & kVisible) ? 0 : 1;
    }
  });
  return state;
}

}  // namespace skelseg
