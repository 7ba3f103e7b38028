#include "skelseg/render/bone_palette.h"

#include <cmath>

namespace skelseg {

std::array<uint8_t, 3> bone_palette(int bone) {
  if (bone < 0) return {128, 128, 128};
  // Hue steps by the golden ratio's fraction: any run of consecutive bones is spread
  // around the circle. Saturation and value alternate so hue neighbours still differ.
  const double hue = std::fmod(0.07 + bone * 0.6180339887498949, 1.0) * 6.0;
  const double s = (bone % 2) ? 0.55 : 0.8;
  const double v = (bone % 3 == 2) ? 0.72 : 0.95;
  const int sector = int(hue) % 6;
  const double f = hue - std::floor(hue);
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = 0, g = 0, b = 0;
  switch (sector) {
    case 0: r = v; g = t; b = p; break;
    case 1: r = q; g = v; b = p; break;
    case 2: r = p; g = v; b = t; break;
    case 3: r = p; g = q; b = v; break;
    case 4: r = t; g = p; b = v; break;
    default: r = v; g = p; b = q; break;
  }
  auto byte = [](double x) { return uint8_t(std::lround(255.0 * x)); };
  return {byte(r), byte(g), byte(b)};
}

std::vector<std::array<uint8_t, 3>> bone_colors(const Mesh& mesh) {
  std::vector<std::array<uint8_t, 3>> out(mesh.bone.size());
  for (size_t v = 0; v < mesh.bone.size(); ++v) out[v] = bone_palette(mesh.bone[v]);
  return out;
}

}  // namespace skelseg
