#include "skelseg/skin/depth_conductance.h"

#include <cmath>
#include <stdexcept>

#include "skelseg/distance/solid_depth.h"

namespace skelseg {

std::vector<float> depth_conductance(const SolidIndex& index, double exponent) {
  if (!(exponent >= 0) || !std::isfinite(exponent)) throw std::invalid_argument("depth_conductance: exponent < 0");
  std::vector<float> depth = solid_depth(index);
  for (float& d : depth) d = float(std::pow(double(d) + 0.5, exponent));
  return depth;
}

}  // namespace skelseg
