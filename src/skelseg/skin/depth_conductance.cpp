#include "skelseg/skin/depth_conductance.h"

#include <cmath>
#include <stdexcept>

#include "skelseg/distance/fast_marching.h"

namespace skelseg {

std::vector<float> depth_conductance(const SolidIndex& index, double exponent) {
  if (!(exponent >= 0) || !std::isfinite(exponent)) throw std::invalid_argument("depth_conductance: exponent < 0");
  std::vector<int32_t> boundary;
  for (int32_t s = 0; s < index.size(); ++s)
    for (int32_t t : index.neighbours[size_t(s)])
      if (t < 0) {
        boundary.push_back(s);
        break;
      }
  std::vector<float> depth;
  fast_marching(index, 1.0, boundary, depth);
  for (float& d : depth) d = float(std::pow(std::isfinite(d) ? double(d) + 0.5 : 0.5, exponent));
  return depth;
}

}  // namespace skelseg
