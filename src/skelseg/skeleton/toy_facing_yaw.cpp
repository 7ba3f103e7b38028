#include "skelseg/skeleton/toy_facing_yaw.h"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skelseg {

namespace {

// The right-hand partner of a left-hand node's name ("l_hip" -> "r_hip"), "" for none.
std::string right_of(const std::string& name) {
  static const std::pair<const char*, const char*> prefixes[] = {{"l_", "r_"}, {"fl_", "fr_"}, {"bl_", "br_"}};
  for (const auto& [l, r] : prefixes) {
    const std::string ls(l);
    if (name.compare(0, ls.size(), ls) == 0) return r + name.substr(ls.size());
  }
  return "";
}

}  // namespace

double toy_facing_yaw(const SkeletonTree& tree, const std::vector<Eigen::Vector3d>& positions_model) {
  if (positions_model.size() != size_t(tree.size()))
    throw std::invalid_argument("toy_facing_yaw: one position per node");
  std::vector<int> partner(size_t(tree.size()), -1);
  for (int n = 0; n < tree.size(); ++n) {
    const std::string r = right_of(tree.names[size_t(n)]);
    const int m = r.empty() ? -1 : tree.index_of(r);
    if (m >= 0) partner[size_t(n)] = m, partner[size_t(m)] = n;
  }
  // A pair counts when its two nodes lie apart, horizontally, by 5% of the skeleton's
  // size or more: the fox's artist put both shoulders on the spine, so its clicks do too.
  Eigen::AlignedBox3d box;
  for (const auto& p : positions_model) box.extend(p);
  const double apart = 0.05 * box.diagonal().norm();
  auto horizontal = [](Eigen::Vector3d v) { return v.y() = 0, v; };
  Eigen::Vector3d left = Eigen::Vector3d::Zero();
  for (int start = 0; start < tree.size(); ++start) {
    if (partner[size_t(start)] < 0 || right_of(tree.names[size_t(start)]).empty()) continue;  // left-hand nodes only
    const int p = tree.parent[size_t(start)];
    if (p >= 0 && partner[size_t(p)] >= 0) continue;  // not the start of a side's chain
    // Down the chain to its first pair that lies apart.
    for (int n = start; n >= 0;) {
      const Eigen::Vector3d d = horizontal(positions_model[size_t(n)] - positions_model[size_t(partner[size_t(n)])]);
      if (d.norm() >= apart) {
        left += d;
        break;
      }
      int next = -1;
      for (int c = 0; c < tree.size() && next < 0; ++c)
        if (tree.parent[size_t(c)] == n && partner[size_t(c)] >= 0) next = c;
      n = next;
    }
  }
  left.y() = 0;
  if (left.norm() < 0.001) return 0.0;
  // front = left x up = (-left.z, 0, left.x) = (sin yaw, 0, cos yaw).
  return std::atan2(-left.z(), left.x());
}

double toy_facing_yaw(const std::vector<RigJoint>& joints) {
  SkeletonTree tree;
  std::vector<Eigen::Vector3d> positions;
  for (const RigJoint& j : joints) tree.names.push_back(j.name), tree.parent.push_back(j.parent), positions.push_back(j.position);
  return toy_facing_yaw(tree, positions);
}

}  // namespace skelseg
