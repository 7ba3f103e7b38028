// What the stages after the clean-up still need from the fused TSDF, kept small enough
// that an edit rerun never reads the TSDF back: the colour of the voxels near the
// surface (the mesh's vertex colours) and the observed voxels the clean-up removed (the
// report's pictures). The TSDF is 15 bytes a voxel (31 MB at 128^3, 0.8 s to read back
// on these machines); this is about 9 bytes per near-surface coloured voxel.
//
// In : the fused volume (the model-aligned grid: TsdfVolume with colour), its clean-up
//      (CleanVolume on the same grid, else std::invalid_argument), options.
// Out: SurfaceColors on the same grid:
//      - voxel/color/weight: every voxel with colour weight > 0 within band_voxels
//        (Chebyshev, in voxels) of a surface voxel (a solid voxel with a non-solid
//        6-neighbour, or the reverse), in increasing dense index; color is RGB, weight the
//        fused colour weight.
//      - ground_observed: dense ids of ground-layer voxels (j < ground_layers) observed
//        inside a surface (weight > 0, tsdf < 0), increasing.
//      - filled_observed_free: dense ids of solid voxels observed free (weight > 0,
//        tsdf >= 0): the interior artefacts the clean-up filled, increasing.
// The band's default (5) covers everything sample_fused_colors reads for a vertex on the
// surface: the 8 voxels of its cell (1 voxel from a surface voxel) and its nearest-colour
// search (3 voxels), so the vertex colours equal those sampled from the whole TSDF.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "skelseg/cleanup/clean_volume.h"
#include "skelseg/core/volume.h"

namespace skelseg {

struct SurfaceColors {
  VolumeGrid grid;
  std::vector<int32_t> voxel;                 // dense indices, increasing
  std::vector<std::array<uint8_t, 3>> color;  // per entry of `voxel`
  std::vector<float> weight;                  // per entry of `voxel`, > 0
  std::vector<int32_t> ground_observed;       // dense indices, increasing
  std::vector<int32_t> filled_observed_free;  // dense indices, increasing
};

struct SurfaceColorsOptions {
  int band_voxels = 5;  // >= 1; Chebyshev distance from a surface voxel (see above)
};

SurfaceColors extract_surface_colors(const TsdfVolume& volume, const CleanVolume& clean,
                                     const SurfaceColorsOptions& options = {});

}  // namespace skelseg
