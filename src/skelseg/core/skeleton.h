// A skeleton tree: named nodes with parents. Bones run parent -> child, one per
// non-root node; bone b's child is the node that defines it. Bones are the
// skeleton graph's vertices; two bones sharing a node are adjacent.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace skelseg {

struct SkeletonTree {
  std::vector<std::string> names;  // node names, in declaration order
  std::vector<int> parent;         // parent node index, -1 for the root

  int size() const { return static_cast<int>(names.size()); }
  int root() const;
  int index_of(const std::string& name) const;  // -1 when absent
  // (parent, child) node indices for each bone, in child-node order.
  std::vector<std::pair<int, int>> bones() const;
  // "parent->child", the bone's name in report.json.
  std::string bone_name(const std::pair<int, int>& bone) const {
    return names[bone.first] + "->" + names[bone.second];
  }
};

}  // namespace skelseg
