// The texture stages and the MeshTexture artifact.
//
//   bake_texture  (scan, mesh, frame) -> MeshTexture: the photos baked onto the final
//     mesh (bake_texture.h). Options section "texture": enabled (default true; false, or a
//     scan with no colour frame, gives an empty texture), size (2048: the atlas edge,
//     texels, 64..8192), texels_per_pixel (1), max_frames (64: at most this many frames,
//     evenly spread over the scan, are read), smoothness (0.5), min_facing (0.15),
//     depth_tolerance_voxels (2), level_seams (true). Counts: charts, photo/fused triangles, frames used,
//     texels_per_pixel, atlas_fill, seam_median_before/after, png_bytes; textured 1, or 0 when
//     there is no texture (the reason is logged as event texture_skipped).
// The skin stage (register_skin_stages.h) takes the texture into the Rig it exports.
#pragma once

#include "skelseg/core/mesh_texture.h"
#include "skelseg/pipeline/artifact.h"
#include "skelseg/pipeline/stage_registry.h"

namespace skelseg {

template <>
struct ArtifactTraits<MeshTexture> {
  static constexpr const char* type = "mesh_texture";
  static std::string serialize(const MeshTexture& texture);
  static MeshTexture deserialize(const std::string& bytes);
};

void register_texture_stages(StageRegistry& registry);

}  // namespace skelseg
