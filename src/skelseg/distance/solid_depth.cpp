#include "skelseg/distance/solid_depth.h"

#include <cmath>

#include "skelseg/distance/fast_marching.h"

namespace skelseg {

std::vector<float> solid_depth(const SolidIndex& index) {
  std::vector<int32_t> boundary;
  for (int32_t s = 0; s < index.size(); ++s)
    for (int32_t t : index.neighbours[size_t(s)])
      if (t < 0) {
        boundary.push_back(s);
        break;
      }
  std::vector<float> depth;
  fast_marching(index, 1.0, boundary, depth);
  for (float& d : depth)
    if (!std::isfinite(d)) d = 0;
  return depth;
}

}  // namespace skelseg
