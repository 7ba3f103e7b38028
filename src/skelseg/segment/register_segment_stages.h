// The segmentation stage of the pipeline (paper 5.2) and its artifact.
//
// assign_and_cut (version 6, options section "segment": method "graph_cut"
//   (label_bones_by_graph_cut.h; "least_cost": assign_bones.h, the paper's nearest bone),
//   cut_threshold 3, relative_softening_m 0.001, cut_data_weight, cut_depth_exponent,
//   cut_near_weight, cut_band, cut_band_voxels, cut_cycles, cut_core_scale;
//   docs/options.md)
//   In : index, skeleton, distance (the bone fields). Out: segmentation (bone per solid
//   voxel, cut mask, the bones seeded by the fallback). Counts: unreachable,
//   adjacent_pairs, cut_pairs, fallback_bones, graph_cut_cycles, graph_cut_free_voxels. Logs a warning
//   per fallback bone.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "skelseg/pipeline/artifact.h"
#include "skelseg/pipeline/stage_registry.h"

namespace skelseg {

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
struct ArtifactTraits<Segmentation> {
  static constexpr const char* type = "segmentation";
  static std::string serialize(const Segmentation& segmentation);
  static Segmentation deserialize(const std::string& bytes);
};

// Needs the distance stages' types registered first (register_distance_stages).
void register_segment_stages(StageRegistry& registry);

}  // namespace skelseg
