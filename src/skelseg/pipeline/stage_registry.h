// The stage registry: stage names -> stage definitions, and artifact type names ->
// deserializers (to read cached outputs back).
//
// Registration is explicit (no static self-registering objects, which static libraries
// drop): each concern adds its stages and types in register_builtin_stages.cpp.
// Registering a malformed stage (no run function, duplicate name, ...) is an
// InternalError: it is a bug, not bad user input.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "skelseg/pipeline/artifact.h"
#include "skelseg/pipeline/stage.h"

namespace skelseg {

// Rebuilds an artifact from its serialized bytes and its known content digest.
// Throws (any exception) when the bytes are not a valid value of the type.
using ArtifactDeserializer =
    std::function<ArtifactPtr(const std::string& bytes, const std::string& digest)>;

class StageRegistry {
 public:
  // `registered_in` (the calling file, by default) gives an empty stage.code its code
  // identity (stage_code_digest.h).
  void add(Stage stage, const char* registered_in = __builtin_FILE());
  void add_type(const std::string& type, ArtifactDeserializer deserialize);
  // A ValueArtifact<T> type, read back with ArtifactTraits<T>::deserialize.
  template <class T>
  void add_type() {
    add_type(artifact_type<T>(), [](const std::string& bytes, const std::string& digest) -> ArtifactPtr {
      return std::make_shared<const ValueArtifact<T>>(ArtifactTraits<T>::deserialize(bytes), digest);
    });
  }

  std::shared_ptr<const Stage> find(const std::string& name) const;  // null when unknown
  const ArtifactDeserializer* deserializer(const std::string& type) const;  // null when unknown
  std::vector<std::string> stage_names() const;  // sorted
  std::vector<std::shared_ptr<const Stage>> stages() const;  // sorted by name

 private:
  std::map<std::string, std::shared_ptr<const Stage>> stages_;
  std::map<std::string, ArtifactDeserializer> types_;
};

// Adds every stage and artifact type the library ships. Each concern appends its own
// registration call here (fusion, cleanup, skeleton, ...).
void register_builtin_stages(StageRegistry& registry);

}  // namespace skelseg
