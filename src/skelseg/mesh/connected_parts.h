// The connected parts of a triangle mesh: vertices joined by triangles share a part.
//
// In : mesh triangles.
// Out: mesh.part (per vertex, 0..parts-1, numbered in order of each part's smallest
//      vertex, so the numbering is deterministic); returns the number of parts.
#pragma once

#include "skelseg/core/mesh.h"

namespace skelseg {

int connected_parts(Mesh& mesh);

}  // namespace skelseg
