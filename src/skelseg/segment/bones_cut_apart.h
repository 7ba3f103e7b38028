// The cut rule (paper 5.2), in one place: two bones are cut apart when they are `threshold`
// or more edges apart in the skeleton graph (bone_graph_distances.h), or not connected in
// it (-1). The paper: "If the graph geodesic is smaller than the threshold (we used 3),
// then we keep them connected." Its readers: the cuts (cut_edges.h), the mesher's regions
// (mesh/mesh_with_cuts.h), the shape relabelling (mesh/relabel_by_bone_shapes.h) and the
// skin's blend (skin/skin_weights.h). What a voxel without a bone (-1) means is
// each reader's own and documented there.
#pragma once

#include <vector>

namespace skelseg {

// a, b: bone indices into graph (both >= 0).
inline bool bones_cut_apart(const std::vector<std::vector<int>>& graph, int a, int b, int threshold) {
  const int g = graph[size_t(a)][size_t(b)];
  return g < 0 || g >= threshold;
}

}  // namespace skelseg
