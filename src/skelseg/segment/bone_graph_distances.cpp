#include "skelseg/segment/bone_graph_distances.h"

#include <queue>

namespace skelseg {

std::vector<std::vector<int>> bone_graph_distances(const SkeletonTree& tree) {
  const auto bones = tree.bones();
  const int nb = static_cast<int>(bones.size());
  // Bones meeting at each node: the bone it ends (as child) and those it starts.
  std::vector<std::vector<int>> at_node(tree.size());
  for (int b = 0; b < nb; ++b) {
    at_node[bones[b].first].push_back(b);
    at_node[bones[b].second].push_back(b);
  }
  std::vector<std::vector<int>> adjacent(nb);
  for (const auto& group : at_node)
    for (const int a : group)
      for (const int b : group)
        if (a != b) adjacent[a].push_back(b);

  std::vector<std::vector<int>> distance(nb, std::vector<int>(nb, -1));
  for (int s = 0; s < nb; ++s) {
    std::queue<int> queue;
    distance[s][s] = 0;
    queue.push(s);
    while (!queue.empty()) {
      const int a = queue.front();
      queue.pop();
      for (const int b : adjacent[a])
        if (distance[s][b] < 0) {
          distance[s][b] = distance[s][a] + 1;
          queue.push(b);
        }
    }
  }
  return distance;
}

}  // namespace skelseg
