// The skinning stages, the BoneWeights and Rig artifacts.
//
//   bone_weights  (index, segment, skeleton) -> BoneWeights
//     options section "skin": method, seed_scale, seed_trim, depth_exponent,
//     radius_falloff. Method "harmonic" (the default): each bone's harmonic weight over
//     the solid (harmonic_bone_weights.h), held at 1 on its core (bone_core_seeds.h) and
//     0 on the other bones' cores, conducting by depth (depth_conductance.h), insulated
//     across the segmentation's cut faces so that no weight blends across a cut, then
//     weighed by each bone's radius (weigh_by_bone_radius.h). Method "geodesic"
//     (paper 5.3, the baseline): no weights (the skinning reads the distance fields).
//     Counts: free_voxels, most_iterations, worst_residual.
//   skin_weights  (mesh, index, distance[bone], weights, skeleton, frame, texture) -> Rig
//     (carrying the texture, texture/register_texture_stages.h, when one was baked)
//     options section "skin": method, falloff (geodesic only), max_influences
//     (skin_weights.h). The rig's joints are the skeleton's nodes in the model frame
//     (parents before children), its mesh the separated mesh, its skin the weights; its
//     name is set by the job (the scan's name).
#pragma once

#include <string>
#include <vector>

#include "skelseg/core/rig.h"
#include "skelseg/pipeline/artifact.h"
#include "skelseg/pipeline/stage_registry.h"

namespace skelseg {

// Per bone (tree.bones() order, named "parent->child"), its weight per solid id; empty
// for method "geodesic".
struct BoneWeights {
  std::vector<std::string> bones;
  std::vector<std::vector<float>> weight;
  int32_t cut_threshold = 3;  // the segmentation's: the skinning blends only bones it keeps joined
};

template <>
struct ArtifactTraits<BoneWeights> {
  static constexpr const char* type = "bone_weights";
  static std::string serialize(const BoneWeights& weights);
  static BoneWeights deserialize(const std::string& bytes);
};

template <>
struct ArtifactTraits<Rig> {
  static constexpr const char* type = "rig";
  static std::string serialize(const Rig& rig);
  static Rig deserialize(const std::string& bytes);
};

void register_skin_stages(StageRegistry& registry);

}  // namespace skelseg
