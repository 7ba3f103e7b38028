// The skeleton graph's geodesic (paper 5.2, Fig. 5): bones are the vertices, and two
// bones sharing a node (parent/child or siblings) are joined by an edge.
//
// In : the tree; its bones are tree.bones() (child-node order).
// Out: D[a][b] = the fewest edges between bones a and b (0 on the diagonal; -1 when
//      not connected, which a valid tree never gives). BFS from every bone: the graph
//      has tens of vertices.
#pragma once

#include <vector>

#include "skelseg/core/skeleton.h"

namespace skelseg {

std::vector<std::vector<int>> bone_graph_distances(const SkeletonTree& tree);

}  // namespace skelseg
