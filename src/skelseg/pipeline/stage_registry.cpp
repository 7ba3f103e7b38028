#include "skelseg/pipeline/stage_registry.h"

#include <set>

#include "skelseg/pipeline/stage_code_digest.h"

namespace skelseg {

void StageRegistry::add(Stage stage, const char* registered_in) {
  auto bad = [&](const std::string& why) {
    throw InternalError("stage '" + stage.name + "' cannot be registered: " + why);
  };
  if (stage.name.empty()) bad("it has no name");
  if (stages_.count(stage.name)) bad("a stage of that name is already registered");
  if (!stage.run) bad("it has no run function");
  if (stage.output_type.empty()) bad("it has no output type");
  if (stage.version < 0) bad("its version is negative");
  if (!stage.default_options.is_object()) bad("its default options are not a JSON object");
  if (stage.code.empty() && registered_in) stage.code = stage_code_digest(registered_in);
  if (stage.options_section.empty() && !stage.default_options.empty()) {
    bad("it has default options but no options section");
  }
  if (stage.for_each.empty() != !stage.items) {
    bad("a fan-out stage needs both for_each and items, a plain stage neither");
  }
  std::set<std::string> names;
  for (const auto& in : stage.inputs) {
    if (in.name.empty() || in.type.empty()) bad("an input has no name or no type");
    if (!names.insert(in.name).second) bad("two inputs are named '" + in.name + "'");
  }
  std::string name = stage.name;
  stages_.emplace(name, std::make_shared<const Stage>(std::move(stage)));
}

void StageRegistry::add_type(const std::string& type, ArtifactDeserializer deserialize) {
  if (type.empty() || !deserialize) throw InternalError("artifact type registration needs a name and a function");
  if (types_.count(type)) throw InternalError("artifact type '" + type + "' is already registered");
  types_.emplace(type, std::move(deserialize));
}

std::shared_ptr<const Stage> StageRegistry::find(const std::string& name) const {
  auto it = stages_.find(name);
  return it == stages_.end() ? nullptr : it->second;
}

const ArtifactDeserializer* StageRegistry::deserializer(const std::string& type) const {
  auto it = types_.find(type);
  return it == types_.end() ? nullptr : &it->second;
}

std::vector<std::string> StageRegistry::stage_names() const {
  std::vector<std::string> out;
  for (const auto& [name, stage] : stages_) out.push_back(name);
  return out;
}

std::vector<std::shared_ptr<const Stage>> StageRegistry::stages() const {
  std::vector<std::shared_ptr<const Stage>> out;
  for (const auto& [name, stage] : stages_) out.push_back(stage);
  return out;
}

}  // namespace skelseg
