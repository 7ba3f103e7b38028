// How far a regression run lets each metric move before a scan counts as regressed.
//
// RegressThresholds: the limits, with their defaults (docs/regress.md explains each;
//   configs/regress/thresholds.json holds these values). Distances in mm, fractions in
//   [0, 1]. A check passes when the measured value is within its limit (<= for a
//   change, >= for the dominant-joint agreement).
// read_regress_thresholds(file): a JSON object {"format": "skelseg-regress-thresholds/1",
//   any subset of the fields below}; fields left out keep their defaults (that is the
//   documented contract of this file, not a silent fallback). Unknown keys, wrong types,
//   negative limits or an agreement outside [0, 1] are InputErrors naming the file and
//   the JSON pointer.
// regress_thresholds_json: every field with its value, in the file's shape.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

namespace skelseg {

struct RegressThresholds {
  // Distance from each vertex of one mesh to the other mesh's surface (point to
  // triangle), in both directions: the mean and the 95th percentile, mm.
  double surface_mean_mm = 0.1;
  double surface_p95_mm = 0.5;
  // Fraction of the new mesh's vertices whose dominant joint (largest skin weight) is
  // named as the nearest baseline vertex's, at least.
  double dominant_joint_agreement = 0.99;
  // Largest move of a joint (same name in both rigs), mm.
  double joint_position_mm = 0.5;
  // A bone's solid voxel count (report.json segmentation.voxels_per_bone) may change by
  // max(bone_voxels_relative * baseline count, bone_voxels_absolute) voxels.
  double bone_voxels_relative = 0.01;
  double bone_voxels_absolute = 2;
  // Relative change of the mesh's vertex and triangle counts.
  double vertex_count_relative = 0.01;
  double triangle_count_relative = 0.01;
  // Validity of the new output: |sum of a vertex's skin weights - 1| at most this.
  double weight_sum_tolerance = 1e-4;
};

RegressThresholds read_regress_thresholds(const std::filesystem::path& file);

nlohmann::json regress_thresholds_json(const RegressThresholds& thresholds);

}  // namespace skelseg
