// Per-vertex normals of a triangle mesh: the area-weighted sum of the normals of the
// triangles around each vertex, normalised.
//
// In : mesh positions and triangles (CCW from outside).
// Out: mesh.normals (unit, outward). A vertex whose triangles cancel out (or that has no
//      triangle) gets +Y, the model frame's up, rather than a zero vector that no
//      exporter accepts.
#pragma once

#include "skelseg/core/mesh.h"

namespace skelseg {

void vertex_normals(Mesh& mesh);

}  // namespace skelseg
