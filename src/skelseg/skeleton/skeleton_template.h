// The skeleton templates of FORMATS.md section 2, and a structural check for any tree.
//
// skeleton_template: "humanoid" (18 nodes, 17 bones) or "quadruped" (20 nodes, 19 bones),
//   nodes in the order FORMATS.md lists them (root first). Any other name throws
//   std::invalid_argument (the annotations reader turns that into an InputError).
// check_tree: "" when the tree has one root, no cycle, known parents and unique,
//   non-empty names; else one sentence naming the problem and the node(s) involved.
#pragma once

#include <string>
#include <vector>

#include "skelseg/core/skeleton.h"

namespace skelseg {

SkeletonTree skeleton_template(const std::string& name);

// The names skeleton_template accepts, for error messages: {"humanoid", "quadruped"}.
std::vector<std::string> skeleton_template_names();

std::string check_tree(const SkeletonTree& tree);

}  // namespace skelseg
