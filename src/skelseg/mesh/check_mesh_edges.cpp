#include "skelseg/mesh/check_mesh_edges.h"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <vector>

namespace skelseg {

MeshEdgeCheck check_mesh_edges(const Mesh& mesh) {
  // Directed half-edges as (min, max, forward?) sorted; each undirected edge of a closed,
  // consistently wound mesh appears exactly twice, once each way.
  struct HalfEdge {
    int32_t a, b;
    bool forward;
    bool operator<(const HalfEdge& o) const {
      return a != o.a ? a < o.a : (b != o.b ? b < o.b : forward < o.forward);
    }
  };
  MeshEdgeCheck check;
  std::vector<HalfEdge> half;
  half.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      ++check.degenerate_triangles;
      continue;
    }
    for (int c = 0; c < 3; ++c) {
      const int32_t u = t[c], v = t[(c + 1) % 3];
      half.push_back({std::min(u, v), std::max(u, v), u < v});
    }
  }
  tbb::parallel_sort(half.begin(), half.end());
  for (size_t i = 0; i < half.size();) {
    size_t j = i;
    int forward = 0;
    while (j < half.size() && half[j].a == half[i].a && half[j].b == half[i].b) forward += half[j++].forward;
    const size_t count = j - i;
    ++check.edges;
    if (count == 1) ++check.open_edges;
    if (count > 2) ++check.overshared_edges;
    if (count == 2 && forward != 1) ++check.misoriented_edges;
    i = j;
  }
  return check;
}

}  // namespace skelseg
