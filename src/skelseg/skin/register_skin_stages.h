// The skinning stage and the Rig artifact.
//
//   skin_weights  (mesh, index, distance[bone], skeleton, frame) -> Rig
//     options section "skin": falloff, max_influences (skin_weights.h). The rig's joints
//     are the skeleton's nodes in the model frame (parents before children), its mesh the
//     separated mesh, its skin the weights; its name is set by the job (the scan's name).
#pragma once

#include "skelseg/core/rig.h"
#include "skelseg/pipeline/artifact.h"
#include "skelseg/pipeline/stage_registry.h"

namespace skelseg {

template <>
struct ArtifactTraits<Rig> {
  static constexpr const char* type = "rig";
  static std::string serialize(const Rig& rig);
  static Rig deserialize(const std::string& bytes);
};

void register_skin_stages(StageRegistry& registry);

}  // namespace skelseg
