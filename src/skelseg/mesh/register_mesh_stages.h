// The meshing stage and the Mesh artifact.
//
//   mesh_with_cuts  (clean, colors, index, segment, skeleton, frame) -> Mesh
//     options section "mesh": cut_gap_voxels, min_part_voxels (mesh_with_cuts.h),
//     bone_by_shape (default true: each vertex's bone re-judged by the bone shapes of
//     the "skeleton" input, relabel_by_bone_shapes.h) and bone_by_shape_margin_voxels
//     (default 2: how much deeper another bone's shape must hold the vertex). The cut threshold is the
//     segmentation's own, so the sheets always follow the cuts that were made.
//   simplify_mesh   (mesh, segment, skeleton, frame) -> Mesh: the mesh cut down to a triangle budget
//     (simplify_mesh.h), each part on its own; options section "mesh": target_triangles
//     (default 60000; 0 keeps the full mesh) and simplify_max_error_voxels (default 1).
//     Counts: triangles_before, triangles, parts_simplified / retried / kept_whole, and the
//     measured geometric error: mean_error_voxels, max_error_voxels (a full-mesh vertex's
//     distance to the kept surface, in voxel sizes: the mean over all, kept ones at 0, from
//     an even sample of at most 16384 dropped ones; the worst of that sample).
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
