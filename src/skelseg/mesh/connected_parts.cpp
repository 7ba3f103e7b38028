#include "skelseg/mesh/connected_parts.h"

#include <algorithm>
#include <numeric>

namespace skelseg {

int connected_parts(Mesh& mesh) {
  std::vector<int32_t> parent(mesh.positions.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const auto& t : mesh.triangles)
    for (int c = 1; c < 3; ++c) {
      const int32_t a = root(t[0]), b = root(t[c]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  mesh.part.assign(mesh.positions.size(), -1);
  std::vector<int32_t> id(mesh.positions.size(), -1);
  int parts = 0;
  for (size_t v = 0; v < parent.size(); ++v) {
    const int32_t r = root(int32_t(v));
    if (id[r] < 0) id[r] = parts++;
    mesh.part[v] = id[r];
  }
  return parts;
}

}  // namespace skelseg
