#include "skelseg/segment/cut_edges.h"

#include <stdexcept>

#include "skelseg/segment/bones_cut_apart.h"

namespace skelseg {

CutEdges cut_edges(const SolidIndex& index, const std::vector<int32_t>& bone_of_voxel,
                   const std::vector<std::vector<int>>& graph_distance,
                   const CutEdgesOptions& options) {
  const int32_t n = index.size();
  if (static_cast<int32_t>(bone_of_voxel.size()) != n)
    throw std::invalid_argument("cut_edges: bone_of_voxel does not match the solid index");
  const int nb = static_cast<int>(graph_distance.size());
  for (const int32_t b : bone_of_voxel)
    if (b >= nb) throw std::invalid_argument("cut_edges: bone index outside the graph");

  // Flattened cut table: cut[a * nb + b] = 1 when bones a and b are separated.
  std::vector<uint8_t> cut(size_t(nb) * nb, 0);
  for (int a = 0; a < nb; ++a)
    for (int b = 0; b < nb; ++b) cut[size_t(a) * nb + b] = bones_cut_apart(graph_distance, a, b, options.threshold);

  CutEdges out;
  out.cut_mask.assign(n, 0);
  // Sequential: one cheap pass over the pairs; writes touch both sides of a pair.
  for (int32_t s = 0; s < n; ++s) {
    const int32_t bs = bone_of_voxel[s];
    const auto& nbr = index.neighbours[s];
    for (int dir = 1; dir < 6; dir += 2) {  // +x, +y, +z: each pair once
      const int32_t u = nbr[dir];
      if (u < 0) continue;
      ++out.adjacent_pairs;
      const int32_t bu = bone_of_voxel[u];
      if (bs < 0 || bu < 0 || !cut[size_t(bs) * nb + bu]) continue;
      ++out.cut_pairs;
      out.cut_mask[s] |= uint8_t(1u << dir);
      out.cut_mask[u] |= uint8_t(1u << (dir ^ 1));
    }
  }
  return out;
}

}  // namespace skelseg
