#include "skelseg/distance/bone_core_seeds.h"

#include <algorithm>
#include <stdexcept>

namespace skelseg {

BoneSeeds bone_core_seeds(const SolidIndex& index, const BoneShape& shape, bool leaf,
                            const BoneCoreOptions& options) {
  if (!(options.scale > 0 && options.scale <= 1)) throw std::invalid_argument("bone_core_seeds: scale outside (0, 1]");
  if (!(options.trim >= 0 && options.trim < 0.5)) throw std::invalid_argument("bone_core_seeds: trim outside [0, 0.5)");
  const Eigen::Vector3d e = shape.c2 - shape.c1;
  const double t1 = options.trim, t2 = leaf ? 1.0 : 1.0 - options.trim;
  const double voxel = index.grid.voxel_size;
  const double r1 = std::max(voxel, options.scale * (shape.r1 + t1 * (shape.r2 - shape.r1)));
  const double r2 = std::max(voxel, options.scale * (shape.r1 + t2 * (shape.r2 - shape.r1)));
  return bone_seeds(index, BoneShape(shape.c1 + t1 * e, r1, shape.c1 + t2 * e, r2));
}

}  // namespace skelseg
