// Stage options from a config JSON: each stage's defaults, overridden by the config.
//
//   config.json: {"fusion": {"voxel_size": 0.002}, "cleanup": {...}}
//
// In : the registry (every stage's options_section and default_options), the parsed
//      config (null = no config: all defaults), its display name for messages, and any
//      top-level keys that are not options sections (e.g. "format").
// Out: stage name -> its options: its default_options with the config's values for those
//      keys. A section may be shared by several stages; each gets only its own keys (the
//      keys it reads, which are what its cache key hashes).
// Errors (InputError naming the config file and the JSON pointer): an unknown section,
// an unknown key in a section (checked recursively in nested objects), or a value whose
// JSON kind differs from the default's (number, whole number, string, bool, array, object).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "skelseg/pipeline/stage_registry.h"

namespace skelseg {

using StageOptions = std::map<std::string, nlohmann::json>;

StageOptions resolve_stage_options(const StageRegistry& registry, const nlohmann::json& config,
                                   const std::string& config_file,
                                   const std::vector<std::string>& other_top_level_keys = {"format"});

// A stage's options from a resolved set; its defaults when it has no entry.
const nlohmann::json& options_for(const StageOptions& options, const Stage& stage);

}  // namespace skelseg
