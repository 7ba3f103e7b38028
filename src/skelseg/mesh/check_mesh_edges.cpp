#include "skelseg/mesh/check_mesh_edges.h"

#include <algorithm>
#include <vector>

namespace skelseg {

MeshEdgeCheck check_mesh_edges(const Mesh& mesh) {
  // Directed half-edges bucketed by their lower vertex (a counting sort: linear, where a
  // comparison sort of a 180k-vertex mesh's million half-edges took 0.1 s), each bucket
  // then sorted by (upper vertex, direction). Each undirected edge of a closed,
  // consistently wound mesh appears exactly twice, once each way.
  struct HalfEdge {
    int32_t b;
    bool forward;
    bool operator<(const HalfEdge& o) const { return b != o.b ? b < o.b : forward < o.forward; }
  };
  MeshEdgeCheck check;
  const size_t n = mesh.positions.size();
  std::vector<uint32_t> start(n + 2, 0);
  auto valid = [n](const std::array<int32_t, 3>& t) {
    for (int32_t v : t)
      if (v < 0 || size_t(v) >= n) return false;  // counted with the degenerate ones
    return t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
  };
  for (const auto& t : mesh.triangles) {
    if (!valid(t)) continue;
    for (int c = 0; c < 3; ++c) ++start[size_t(std::min(t[c], t[(c + 1) % 3])) + 2];
  }
  for (size_t v = 2; v < start.size(); ++v) start[v] += start[v - 1];
  std::vector<HalfEdge> half(start.back());
  for (const auto& t : mesh.triangles) {
    if (!valid(t)) {
      ++check.degenerate_triangles;
      continue;
    }
    for (int c = 0; c < 3; ++c) {
      const int32_t u = t[c], v = t[(c + 1) % 3];
      half[start[size_t(std::min(u, v)) + 1]++] = {std::max(u, v), u < v};
    }
  }
  // start[a] .. start[a + 1] is now vertex a's bucket.
  for (size_t a = 0; a < n; ++a) {
    const auto first = half.begin() + start[a], last = half.begin() + start[a + 1];
    std::sort(first, last);
    for (auto i = first; i != last;) {
      auto j = i;
      int forward = 0;
      while (j != last && j->b == i->b) forward += (j++)->forward;
      const auto count = j - i;
      ++check.edges;
      if (count == 1) ++check.open_edges;
      if (count > 2) ++check.overshared_edges;
      if (count == 2 && forward != 1) ++check.misoriented_edges;
      i = j;
    }
  }
  return check;
}

}  // namespace skelseg
