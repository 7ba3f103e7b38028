#include "skelseg/cleanup/close_bottom.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>

#include "skelseg/core/error.h"

namespace skelseg {

size_t close_bottom(const VolumeGrid& g, const ModelAlignedGrid& aligned, const GroundRemoval& ground,
                    const std::vector<uint8_t>& solid, float truncation, float epsilon,
                    std::vector<float>& sdf) {
  if (solid.size() != g.count() || sdf.size() != g.count()) {
    throw InternalError("close_bottom: arrays do not match the grid");
  }
  if (!(epsilon > 0 && truncation > epsilon)) {
    throw InternalError("close_bottom: need 0 < epsilon < truncation");
  }
  const int nx = g.dims.x(), ny = g.dims.y();
  const int g0 = std::clamp(ground.ground_layers, 0, ny);
  // Only layers within truncation above h can change: below that h - y < -truncation.
  const int top = std::min(ny, g0 + 2 + static_cast<int>(truncation / g.voxel_size));
  return tbb::parallel_reduce(
      tbb::blocked_range<int>(0, g.dims.z()), size_t(0),
      [&](const tbb::blocked_range<int>& ks, size_t cap) {
        for (int k = ks.begin(); k < ks.end(); ++k) {
          for (int j = 0; j < top; ++j) {
            const float below_cut = static_cast<float>(ground.cut_height - aligned.layer_y(j));  // h - y
            const size_t base = g.index(0, j, k);
            for (int i = 0; i < nx; ++i) {
              float& s = sdf[base + i];
              if (j < g0) {
                s = std::clamp(below_cut, epsilon, truncation);
              } else if (solid[base + i]) {
                s = std::min(std::max(s, below_cut), -epsilon);
                cap += j == g0 ? 1 : 0;
              }
            }
          }
        }
        return cap;
      },
      [](size_t a, size_t b) { return a + b; });
}

}  // namespace skelseg
