// The fused colour at each mesh vertex.
//
// In : the fused TsdfVolume (colour and colour weight per voxel) or the colours kept near
//      the surface (SurfaceColors), world_to_model, the
//      mesh positions (model frame, m).
// Out: mesh.colors: the trilinear blend of the 8 voxels around the vertex, each weighted
//      by its colour weight, so never-coloured voxels (weight 0) add nothing; where none of
//      the 8 is coloured, the nearest coloured voxel within `search_voxels`; else
//      `fallback`. Returns the number of vertices that got the fallback.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>

#include "skelseg/cleanup/extract_surface_colors.h"
#include "skelseg/core/mesh.h"
#include "skelseg/core/volume.h"

namespace skelseg {

struct SampleColorOptions {
  int search_voxels = 3;                                  // radius of the nearest-colour search
  std::array<uint8_t, 3> fallback = {{128, 128, 128}};  // colour of vertices nothing coloured
};

size_t sample_fused_colors(const TsdfVolume& volume, const Eigen::Isometry3d& world_to_model, Mesh& mesh,
                           const SampleColorOptions& options = {});
// The same from the colours kept near the surface (extract_surface_colors.h): equal
// results for vertices on the clean surface, without the whole TSDF.
size_t sample_fused_colors(const SurfaceColors& colors, const Eigen::Isometry3d& world_to_model, Mesh& mesh,
                           const SampleColorOptions& options = {});

}  // namespace skelseg
