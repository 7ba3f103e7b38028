#include "skelseg/pipeline/stage.h"

namespace skelseg {

StageInputs::StageInputs(std::vector<StageInputSpec> specs, std::vector<ArtifactPtr> artifacts)
    : specs_(std::move(specs)), artifacts_(std::move(artifacts)) {
  if (specs_.size() != artifacts_.size()) {
    throw InternalError("stage inputs: " + std::to_string(specs_.size()) + " declared, " +
                        std::to_string(artifacts_.size()) + " given");
  }
}

const ArtifactPtr& StageInputs::ptr(size_t index) const {
  if (index >= artifacts_.size()) {
    throw InternalError("stage input index " + std::to_string(index) + " out of range");
  }
  return artifacts_[index];
}

const ArtifactPtr& StageInputs::ptr(const std::string& name) const {
  for (size_t i = 0; i < specs_.size(); ++i) {
    if (specs_[i].name == name) return artifacts_[i];
  }
  throw InternalError("stage has no input named '" + name + "'");
}

const Artifact& StageInputs::operator[](size_t index) const { return *ptr(index); }
const Artifact& StageInputs::at(const std::string& name) const { return *ptr(name); }

const CollectionArtifact& StageInputs::collection(const std::string& name) const {
  auto* c = dynamic_cast<const CollectionArtifact*>(&at(name));
  if (!c) throw InternalError("stage input '" + name + "' is not a collection");
  return *c;
}

}  // namespace skelseg
