#include "skelseg/pipeline/stage_record.h"

#include <cmath>

namespace skelseg {

nlohmann::json stage_record_json(const StageRecord& r) {
  nlohmann::json j = nlohmann::json::object();
  j["name"] = r.name;
  j["item"] = r.item.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.item);
  j["wall_s"] = std::round(r.wall_s * 1e6) / 1e6;  // microseconds are plenty
  j["cache"] = r.hit ? "hit" : "miss";
  if (!r.hit) j["why"] = r.why;
  j["counts"] = r.counts;
  return j;
}

nlohmann::json stage_records_json(const std::vector<StageRecord>& records) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : records) out.push_back(stage_record_json(r));
  return out;
}

}  // namespace skelseg
