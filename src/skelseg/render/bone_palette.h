// Distinct, stable colours per bone for the report's pictures.
//
// bone_palette: RGB for a bone index; the same index always gets the same colour, and
//   neighbouring indices get well separated hues (golden-ratio hue steps, alternating
//   saturation and value). A negative index (no bone) is mid grey (128, 128, 128).
// bone_colors: per vertex of a mesh the palette colour of its bone (Mesh::bone).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "skelseg/core/mesh.h"

namespace skelseg {

std::array<uint8_t, 3> bone_palette(int bone);

std::vector<std::array<uint8_t, 3>> bone_colors(const Mesh& mesh);

}  // namespace skelseg
