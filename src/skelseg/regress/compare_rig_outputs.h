// Compares a job's new outputs with the baseline's stored ones, metric by metric,
// against the thresholds (read_regress_thresholds.h).
//
// In : the new and the baseline outputs (rig read from the .glb, report.json), the bone
//   names in report.json's voxels_per_bone order ("parent->child"; empty = unnamed,
//   "bone i" is used), thresholds. Rigs are in the model frame, metres.
// Out: RigComparison: one RegressCheck per gated metric, in this order:
//   validity                   problems in the new output (check_rig_outputs.h); 0 allowed
//   surface_mean_mm.new_to_baseline / .baseline_to_new   mean vertex-to-surface distance
//   surface_p95_mm.new_to_baseline / .baseline_to_new    95th percentile (nearest rank)
//   dominant_joint_agreement   fraction of new vertices whose largest-weight joint has the
//                              name of the nearest baseline vertex's (of any baseline vertex
//                              at that position: cuts leave one vertex per side); at least
//                              the limit
//   joint_names                joints in one rig only; 0 allowed
//   joint_position_mm          largest move of a joint present in both (detail names it)
//   bone_count                 |bones in new - bones in baseline| (voxels_per_bone); 0
//   bone_voxels                the worst bone's change in solid voxels, against its
//                              allowance max(relative * baseline, absolute)
//   vertex_count_relative, triangle_count_relative   |new - baseline| / baseline
// and the ungated measures (timing: wall_s of both reports and their ratio; the counts).
// A metric that cannot be measured (no vertex) gets +infinity and fails.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "skelseg/core/rig.h"
#include "skelseg/regress/read_regress_thresholds.h"

namespace skelseg {

struct RegressCheck {
  std::string metric;
  double value = 0;
  double limit = 0;
  bool at_least = false;  // passes when value >= limit (else value <= limit)
  std::string unit;       // "mm", "" (a count or a fraction)
  std::string detail;     // which joint, bone or problem; may be empty
  bool passed() const { return at_least ? value >= limit : value <= limit; }
  // "surface_p95_mm.new_to_baseline = 3.21 mm, limit <= 0.5 mm: 2.71 mm beyond (detail)"
  std::string message() const;
};

struct RigOutputs {
  Rig rig;
  nlohmann::json report;
};

struct RigComparison {
  std::vector<RegressCheck> checks;
  nlohmann::json measures = nlohmann::json::object();  // ungated: timing, counts
  bool regressed() const;
  std::vector<const RegressCheck*> failed() const;
};

RigComparison compare_rig_outputs(const RigOutputs& now, const RigOutputs& baseline,
                                  const std::vector<std::string>& bone_names, const RegressThresholds& thresholds);

// Reads report.json and the .glb it names in "outputs" (beside it), as compare needs.
// Errors: InputError naming the file and field (no "outputs"/"glb", unreadable files,
// "nodes" not an object, "wall_s" or segmentation.voxels_per_bone not counts).
RigOutputs read_rig_outputs(const std::string& report_json);

// The largest-weight joint of each vertex (ties: the earlier slot), -1 when the vertex
// has no positive weight.
std::vector<int> dominant_joints(const SkinWeights& skin);

}  // namespace skelseg
