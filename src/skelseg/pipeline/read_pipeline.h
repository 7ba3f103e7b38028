// Pipeline definitions: a JSON file naming stage instances and their inputs.
//
//   {"pipeline": "scan_to_rig", "stages": [
//     {"id": "fuse",     "stage": "fuse_tsdf",     "inputs": ["scan"]},
//     {"id": "distance", "stage": "bone_distance", "inputs": ["solid", "skeleton"], "for_each": "bone"}],
//    "outputs": {"tsdf_vdb": "fuse"}}
//   "outputs" (optional) names, per output kind the job writes, the node it comes from.
//
// In : the file (or parsed JSON and its display name), the registry, and the job's
//      sources (id -> artifact type, e.g. {"scan": "scan", "annotations": "annotations"}).
// Out: a Pipeline whose nodes are in topological order (file order among ready stages),
//      or an InputError naming the file and the JSON pointer of: a missing/unknown
//      field, a duplicate id, an unknown stage, an unknown input id, a wrong number of
//      inputs, an input type mismatch, a for_each that does not match the stage, a cycle.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "skelseg/pipeline/stage_registry.h"

namespace skelseg {

struct PipelineNode {
  std::string id;                      // e.g. "fuse": names its output and its run records
  std::shared_ptr<const Stage> stage;  // the stage definition it runs
  std::vector<std::string> inputs;     // source ids or ids of earlier nodes, in stage input order
  ArtifactDeserializer deserialize;    // for the stage's output type (cache hits)
  std::string pointer;                 // JSON pointer of the node in the file, for messages
};

struct Pipeline {
  std::string name;                            // "pipeline" field
  std::string file;                            // display name of the definition
  std::map<std::string, std::string> sources;  // job input id -> artifact type
  std::vector<PipelineNode> nodes;             // topological order
  // "outputs": output kind (e.g. "tsdf_vdb", "glb") -> id of the node it is written from.
  std::map<std::string, std::string> outputs;
};

Pipeline read_pipeline(const std::filesystem::path& path, const StageRegistry& registry,
                       const std::map<std::string, std::string>& sources);
Pipeline parse_pipeline(const nlohmann::json& definition, const std::string& file,
                        const StageRegistry& registry,
                        const std::map<std::string, std::string>& sources);

}  // namespace skelseg
