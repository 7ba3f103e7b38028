// The separation stages of the pipeline (paper 5.2): the solid index, node radii,
// one distance field per bone (fan-out), and the voxel assignment with its cuts.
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
// assign_and_cut (version 2, options section "segment": cut_threshold 3)
//   In : index, skeleton, distance (the bone fields). Out: segmentation (bone per solid
//   voxel, cut mask, the bones seeded by the fallback). Counts: unreachable,
//   adjacent_pairs, cut_pairs, fallback_bones. Logs a warning per fallback bone.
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

// Each solid voxel's bone and the cut directions (segment/cut_edges.h).
struct Segmentation {
  std::vector<int32_t> bone;       // per solid id; -1 unreachable
  std::vector<uint8_t> cut_mask;   // per solid id: bit d set = the pair towards direction d is cut
  std::vector<int64_t> voxels_per_bone;
  int64_t unreachable = 0;
  int64_t adjacent_pairs = 0;
  int64_t cut_pairs = 0;
  int32_t cut_threshold = 3;       // the graph distance the cuts were made at (the mesher uses it)
  // Bones whose shape held no solid voxel, seeded at the solid voxel nearest their
  // segment (BoneField::fallback): the report warns about each (a node off the toy).
  std::vector<std::string> fallback_bones;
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
template <>
struct ArtifactTraits<Segmentation> {
  static constexpr const char* type = "segmentation";
  static std::string serialize(const Segmentation& segmentation);
  static Segmentation deserialize(const std::string& bytes);
};

void register_distance_stages(StageRegistry& registry);

}  // namespace skelseg
