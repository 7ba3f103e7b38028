#include "skelseg/distance/bone_distances.h"

#include <tbb/parallel_for.h>

namespace skelseg {

std::vector<std::vector<float>> bone_distances(
    const SolidIndex& index, const std::vector<std::vector<int32_t>>& seeds_per_bone,
    const FastMarchingOptions& options) {
  std::vector<std::vector<float>> fields(seeds_per_bone.size());
  // Grain 1: a bone is a large task; the scheduler balances uneven bones.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, seeds_per_bone.size(), 1),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t b = r.begin(); b != r.end(); ++b)
                        fast_marching(index, index.grid.voxel_size, seeds_per_bone[b], fields[b],
                                      options);
                    });
  return fields;
}

}  // namespace skelseg
