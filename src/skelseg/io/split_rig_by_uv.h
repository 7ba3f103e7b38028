// A textured rig as glTF stores it: glTF attributes are per vertex, and a vertex on a
// texture chart's seam has one UV in each chart, so there is one glTF vertex per
// (vertex, UV) pair, every other attribute (position, normal, colour, bone, part, skin)
// copied.
//
// In : a rig with a texture (Rig::texture.corner_uv parallel to the triangles).
// Out: SplitRig: the rig with its vertices split (in first-use order over the triangles'
//      corners; triangles keep their order, texture dropped) and each split vertex's UV
//      as normalised uint16 (KHR_mesh_quantization; 1/32 texel of a 2048 atlas).
//      write_gltf writes exactly this; tests read their expectations from it.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "skelseg/core/rig.h"

namespace skelseg {

struct SplitRig {
  Rig rig;
  std::vector<std::array<uint16_t, 2>> uv;  // per split vertex
};

SplitRig split_rig_by_uv(const Rig& rig);

}  // namespace skelseg
