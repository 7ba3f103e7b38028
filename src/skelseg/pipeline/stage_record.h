// Run records: one per stage run (one per item for a fan-out stage), for the log,
// the progress stream and report.json's "stages" array:
//   {"name": "distance", "item": "l_elbow->l_wrist", "wall_s": 0.01, "cache": "miss",
//    "why": "input changed", "counts": {"voxels": 1234}}
// "why" is present for misses only. wall_s of a hit is the time to load the entry.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace skelseg {

struct StageRecord {
  std::string name;  // the pipeline's stage id
  std::string item;  // "" for a stage that runs once (written as null)
  double wall_s = 0;
  bool hit = false;
  std::string why;   // for a miss: "new", "options changed", ..., "no cache"
  nlohmann::json counts = nlohmann::json::object();
  std::string key;             // cache key, "" without a cache (not in the report)
  std::string output_digest;   // the output's content digest, "" without a cache
};

nlohmann::json stage_record_json(const StageRecord& record);
// The report.json "stages" array, in the given (pipeline) order.
nlohmann::json stage_records_json(const std::vector<StageRecord>& records);

}  // namespace skelseg
