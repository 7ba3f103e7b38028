// The meshing stage and the Mesh artifact.
//
//   mesh_with_cuts  (clean, fuse, index, segment, skeleton, frame) -> Mesh
//     options section "mesh": cut_gap_voxels (mesh_with_cuts.h). The cut threshold is
//     the segmentation's own, so the sheets always follow the cuts that were made.
#pragma once

#include "skelseg/core/mesh.h"
#include "skelseg/pipeline/artifact.h"
#include "skelseg/pipeline/stage_registry.h"

namespace skelseg {

template <>
struct ArtifactTraits<Mesh> {
  static constexpr const char* type = "mesh";
  static std::string serialize(const Mesh& mesh);
  static Mesh deserialize(const std::string& bytes);
};

void register_mesh_stages(StageRegistry& registry);

}  // namespace skelseg
