#include "skelseg/regress/read_regress_thresholds.h"

#include <string>
#include <utility>
#include <vector>

#include "skelseg/core/json_reader.h"

namespace skelseg {

namespace {

const char* kThresholdsFormat = "skelseg-regress-thresholds/1";

// Every field by its JSON name, so reading and writing share one list.
std::vector<std::pair<const char*, double RegressThresholds::*>> threshold_fields() {
  return {{"surface_mean_mm", &RegressThresholds::surface_mean_mm},
          {"surface_p95_mm", &RegressThresholds::surface_p95_mm},
          {"dominant_joint_agreement", &RegressThresholds::dominant_joint_agreement},
          {"joint_position_mm", &RegressThresholds::joint_position_mm},
          {"bone_voxels_relative", &RegressThresholds::bone_voxels_relative},
          {"bone_voxels_absolute", &RegressThresholds::bone_voxels_absolute},
          {"vertex_count_relative", &RegressThresholds::vertex_count_relative},
          {"triangle_count_relative", &RegressThresholds::triangle_count_relative},
          {"weight_sum_tolerance", &RegressThresholds::weight_sum_tolerance}};
}

}  // namespace

RegressThresholds read_regress_thresholds(const std::filesystem::path& file) {
  const nlohmann::json doc = read_json_file(file);
  JsonRef root(doc, file.string());
  if (!root.is_object()) root.fail("expected an object of thresholds");
  std::vector<std::string> allowed = {"format"};
  for (const auto& [name, field] : threshold_fields()) allowed.push_back(name);
  root.only_keys(allowed);
  if (root.has("format") && root["format"].string() != kThresholdsFormat)
    root["format"].fail(std::string("expected \"") + kThresholdsFormat + "\", got \"" + root["format"].string() + "\"");
  RegressThresholds t;
  for (const auto& [name, field] : threshold_fields())
    if (root.has(name)) t.*field = root[name].non_negative();
  if (root.has("dominant_joint_agreement") && t.dominant_joint_agreement > 1)
    root["dominant_joint_agreement"].fail("expected a fraction in [0, 1]");
  return t;
}

nlohmann::json regress_thresholds_json(const RegressThresholds& thresholds) {
  nlohmann::json out = {{"format", kThresholdsFormat}};
  for (const auto& [name, field] : threshold_fields()) out[name] = thresholds.*field;
  return out;
}

}  // namespace skelseg
