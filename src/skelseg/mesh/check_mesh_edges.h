// Closedness and winding of a triangle mesh, as a test or a report states them.
//
// In : mesh triangles.
// Out: MeshEdgeCheck: undirected edges; open edges (in one triangle only), edges in more
//      than two triangles, and edges whose two triangles run the same way (misoriented).
//      A closed, consistently wound mesh has all three zero; degenerate triangles (a
//      vertex twice, or an index outside the vertices) are counted apart. Linear time.
#pragma once

#include <cstdint>

#include "skelseg/core/mesh.h"

namespace skelseg {

struct MeshEdgeCheck {
  int64_t edges = 0;
  int64_t open_edges = 0;
  int64_t overshared_edges = 0;
  int64_t misoriented_edges = 0;
  int64_t degenerate_triangles = 0;
  bool watertight() const {
    return open_edges == 0 && overshared_edges == 0 && misoriented_edges == 0 && degenerate_triangles == 0;
  }
};

MeshEdgeCheck check_mesh_edges(const Mesh& mesh);

}  // namespace skelseg
