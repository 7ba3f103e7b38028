// Is a job's output a valid rig? The checks a regression run makes on every new output
// before comparing it (a baseline may not hide a broken file).
//
// In : the rig read back from the .glb (read_glb_rig.h), the job's report.json, the
//   tolerance on weight sums. Out: one sentence per kind of problem found (empty when
//   valid), each with the count and the first offender:
//   - positions or normals not finite; a triangle index out of range;
//   - skin weights negative or not finite, or a vertex whose weights do not sum to 1
//     within the tolerance, or a non-zero weight naming a joint that does not exist;
//   - joints: a duplicate name, not exactly one root, a joint named as no node of
//     report.json "nodes", a node with no joint.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "skelseg/core/rig.h"

namespace skelseg {

std::vector<std::string> rig_output_problems(const Rig& rig, const nlohmann::json& report, double weight_sum_tolerance);

}  // namespace skelseg
