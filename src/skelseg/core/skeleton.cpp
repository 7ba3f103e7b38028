#include "skelseg/core/skeleton.h"

namespace skelseg {

int SkeletonTree::root() const {
  for (int i = 0; i < size(); ++i)
    if (parent[i] < 0) return i;
  return -1;
}

int SkeletonTree::index_of(const std::string& name) const {
  for (int i = 0; i < size(); ++i)
    if (names[i] == name) return i;
  return -1;
}

std::vector<std::pair<int, int>> SkeletonTree::bones() const {
  std::vector<std::pair<int, int>> out;
  for (int i = 0; i < size(); ++i)
    if (parent[i] >= 0) out.emplace_back(parent[i], i);
  return out;
}

}  // namespace skelseg
