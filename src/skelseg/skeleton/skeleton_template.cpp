#include "skelseg/skeleton/skeleton_template.h"

#include <set>
#include <stdexcept>
#include <utility>

namespace skelseg {

namespace {

// (node, parent) pairs, parents declared before their children; "" = root.
using NodeList = std::vector<std::pair<const char*, const char*>>;

const NodeList& humanoid_nodes() {
  static const NodeList nodes = {
      {"pelvis", ""},          {"spine", "pelvis"},        {"neck", "spine"},
      {"head", "neck"},        {"l_shoulder", "neck"},     {"l_elbow", "l_shoulder"},
      {"l_wrist", "l_elbow"},  {"l_hand", "l_wrist"},      {"r_shoulder", "neck"},
      {"r_elbow", "r_shoulder"}, {"r_wrist", "r_elbow"},   {"r_hand", "r_wrist"},
      {"l_hip", "pelvis"},     {"l_knee", "l_hip"},        {"l_foot", "l_knee"},
      {"r_hip", "pelvis"},     {"r_knee", "r_hip"},        {"r_foot", "r_knee"},
  };
  return nodes;
}

const NodeList& quadruped_nodes() {
  static const NodeList nodes = {
      {"pelvis", ""},            {"spine", "pelvis"},         {"chest", "spine"},
      {"neck", "chest"},         {"head", "neck"},            {"nose", "head"},
      {"tail_mid", "pelvis"},    {"tail_tip", "tail_mid"},    {"fl_shoulder", "chest"},
      {"fl_elbow", "fl_shoulder"}, {"fl_paw", "fl_elbow"},    {"fr_shoulder", "chest"},
      {"fr_elbow", "fr_shoulder"}, {"fr_paw", "fr_elbow"},    {"bl_hip", "pelvis"},
      {"bl_knee", "bl_hip"},     {"bl_paw", "bl_knee"},       {"br_hip", "pelvis"},
      {"br_knee", "br_hip"},     {"br_paw", "br_knee"},
  };
  return nodes;
}

SkeletonTree build(const NodeList& nodes) {
  SkeletonTree tree;
  for (const auto& [name, parent] : nodes) {
    tree.names.emplace_back(name);
    tree.parent.push_back(*parent ? tree.index_of(parent) : -1);
  }
  return tree;
}

}  // namespace

std::vector<std::string> skeleton_template_names() { return {"humanoid", "quadruped"}; }

SkeletonTree skeleton_template(const std::string& name) {
  if (name == "humanoid") return build(humanoid_nodes());
  if (name == "quadruped") return build(quadruped_nodes());
  throw std::invalid_argument("unknown skeleton template \"" + name +
                              "\" (expected \"humanoid\" or \"quadruped\")");
}

std::string check_tree(const SkeletonTree& tree) {
  const int n = tree.size();
  if (n == 0) return "the skeleton has no nodes";
  if (tree.parent.size() != tree.names.size()) {
    return "the skeleton has " + std::to_string(n) + " names but " +
           std::to_string(tree.parent.size()) + " parents";
  }
  std::set<std::string> seen;
  for (const auto& name : tree.names) {
    if (name.empty()) return "a node has an empty name";
    if (!seen.insert(name).second) return "node \"" + name + "\" is declared twice";
  }
  std::vector<int> roots;
  for (int i = 0; i < n; ++i) {
    int p = tree.parent[i];
    if (p < -1 || p >= n) return "node \"" + tree.names[i] + "\" has an unknown parent";
    if (p == i) return "node \"" + tree.names[i] + "\" is its own parent (a cycle)";
    if (p == -1) roots.push_back(i);
  }
  if (roots.empty()) return "the skeleton has no root (every node has a parent, so there is a cycle)";
  if (roots.size() > 1) {
    return "the skeleton has " + std::to_string(roots.size()) + " roots (\"" +
           tree.names[roots[0]] + "\" and \"" + tree.names[roots[1]] +
           "\"); exactly one node may have no parent";
  }
  // With one root and n-1 parent links, the tree is connected iff it has no cycle.
  // Walking up n steps from any node either reaches the root or lands on a cycle.
  for (int i = 0; i < n; ++i) {
    int v = i;
    for (int steps = 0; steps < n && v != -1; ++steps) v = tree.parent[v];
    if (v != -1) {
      std::string cycle = tree.names[v];
      for (int u = tree.parent[v]; u != v; u = tree.parent[u]) cycle += " -> " + tree.names[u];
      return "the skeleton has a cycle of parents (" + cycle + " -> " + tree.names[v] +
             "), so not every node reaches the root \"" + tree.names[roots[0]] + "\"";
    }
  }
  return "";
}

}  // namespace skelseg
