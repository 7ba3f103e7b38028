#include "skelseg/pipeline/resolve_stage_options.h"

#include <algorithm>

#include "skelseg/core/json_reader.h"

namespace skelseg {

namespace {

// Merges b's keys into a (objects recursively); a key with two different non-object
// defaults keeps a's, which only matters for the kind check.
void merge_defaults(nlohmann::json& a, const nlohmann::json& b) {
  for (auto it = b.begin(); it != b.end(); ++it) {
    auto found = a.find(it.key());
    if (found == a.end()) {
      a[it.key()] = it.value();
    } else if (found->is_object() && it->is_object()) {
      merge_defaults(*found, *it);
    }
  }
}

// Checks a config value against the default it overrides; returns the value to use
// (a whole number given for a real-valued default becomes a real, so 1 and 1.0 key alike).
nlohmann::json checked_value(const JsonRef& given, const nlohmann::json& def) {
  const nlohmann::json& v = given.value();
  if (def.is_null()) return v;
  if (def.is_object()) {
    if (!v.is_object()) given.fail("expected an object of options, got " + describe_json(v));
    std::vector<std::string> allowed;
    for (auto it = def.begin(); it != def.end(); ++it) allowed.push_back(it.key());
    given.only_keys(allowed);
    nlohmann::json out = nlohmann::json::object();
    for (auto it = v.begin(); it != v.end(); ++it) out[it.key()] = checked_value(given[it.key()], def[it.key()]);
    return out;
  }
  if (def.is_number_float()) return given.number();
  if (def.is_number_integer()) {
    long long i = given.integer();
    if (def.is_number_unsigned() && i < 0) given.fail("expected a whole number >= 0, got " + describe_json(v));
    return i;
  }
  if (def.is_boolean()) return given.boolean();
  if (def.is_string()) return given.string();
  if (def.is_array() && !v.is_array()) given.fail("expected an array, got " + describe_json(v));
  return v;
}

// Overrides `target`'s keys (only those it has) with the checked config values.
void apply_overrides(nlohmann::json& target, const nlohmann::json& checked) {
  for (auto it = target.begin(); it != target.end(); ++it) {
    auto c = checked.find(it.key());
    if (c == checked.end()) continue;
    if (it->is_object() && c->is_object()) apply_overrides(*it, *c);
    else *it = *c;
  }
}

}  // namespace

StageOptions resolve_stage_options(const StageRegistry& registry, const nlohmann::json& config,
                                   const std::string& config_file,
                                   const std::vector<std::string>& other_top_level_keys) {
  std::map<std::string, nlohmann::json> section_defaults;
  for (const auto& stage : registry.stages()) {
    if (stage->options_section.empty()) continue;
    auto [it, fresh] = section_defaults.emplace(stage->options_section, nlohmann::json::object());
    (void)fresh;
    merge_defaults(it->second, stage->default_options);
  }

  std::map<std::string, nlohmann::json> checked_sections;
  if (!config.is_null()) {
    JsonRef root(config, config_file);
    std::vector<std::string> allowed = other_top_level_keys;
    for (const auto& [section, defaults] : section_defaults) allowed.push_back(section);
    root.only_keys(allowed);
    for (const auto& [section, defaults] : section_defaults) {
      if (root.has(section)) checked_sections[section] = checked_value(root[section], defaults);
    }
  }

  StageOptions out;
  for (const auto& stage : registry.stages()) {
    nlohmann::json options = stage->default_options;
    auto c = checked_sections.find(stage->options_section);
    if (c != checked_sections.end()) apply_overrides(options, c->second);
    out[stage->name] = std::move(options);
  }
  return out;
}

const nlohmann::json& options_for(const StageOptions& options, const Stage& stage) {
  auto it = options.find(stage.name);
  return it == options.end() ? stage.default_options : it->second;
}

}  // namespace skelseg
