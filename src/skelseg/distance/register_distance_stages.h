// The distance stages of the pipeline (paper 5.2): the solid index, node radii and one
// distance field per bone (fan-out). The voxel assignment and its cuts, which read the
// fields, are segment/register_segment_stages.h.
//
// index_solid (version 1)            In : clean. Out: solid_index (SolidIndex).
// estimate_node_radii (version 2, options section "skeleton": radius_scale 1.0)
//   In : clean, skeleton. Out: skeleton, every node with a radius: the given one, or
//   estimate_node_radius.h's from the solid (radius_estimated = true).
//   Counts: estimated.
// bone_distance (for_each "bone", version 1)
//   In : index (solid_index), skeleton. Per bone "parent->child": seeds = solid voxels
//   inside the bone's shape (bone_seeds.h), first-order fast marching over the solid.
//   Out per bone: bone_field. Its cache key covers only the bone's two nodes.
//   Counts: seeds, reached, fallback (1 when the shape held no solid voxel).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "skelseg/distance/solid_index.h"
#include "skelseg/pipeline/artifact.h"
#include "skelseg/pipeline/stage_registry.h"

namespace skelseg {

// One bone's geodesic distance (m) per solid voxel (+inf where unreachable).
struct BoneField {
  std::string bone;             // "parent->child"
  std::vector<float> distance;  // per solid id
  int64_t seeds = 0;
  bool fallback = false;
};

template <>
struct ArtifactTraits<SolidIndex> {
  static constexpr const char* type = "solid_index";
  static std::string serialize(const SolidIndex& index);
  static SolidIndex deserialize(const std::string& bytes);
};
template <>
struct ArtifactTraits<BoneField> {
  static constexpr const char* type = "bone_field";
  static std::string serialize(const BoneField& field);
  static BoneField deserialize(const std::string& bytes);
};
void register_distance_stages(StageRegistry& registry);

}  // namespace skelseg
