// Fuses every frame of a scan into a TSDF volume.
//
// In : a Scan (frames are decoded here, in parallel, and integrated in frame order),
//      the volume grid (see choose_volume_grid.h) and the fusion options.
// Out: the TsdfVolume (tsdf in metres, weight, RGB colour); FuseStats with counts.
// Bad frames (wrong bit depth or size, missing file) are InputErrors naming the file.
#pragma once

#include <cstddef>

#include "skelseg/core/scan.h"
#include "skelseg/core/volume.h"
#include "skelseg/fusion/integrate_frame.h"

namespace skelseg {

struct FuseStats {
  size_t frames = 0;           // frames integrated
  size_t depth_pixels = 0;     // valid depth pixels over all frames
  size_t observed_voxels = 0;  // voxels with weight > 0
  size_t surface_voxels = 0;   // observed voxels with |tsdf| < truncation
  double decode_s = 0;         // summed image decoding time (parallel, so may exceed wall time)
  double integrate_s = 0;      // integration wall time
};

TsdfVolume fuse_tsdf(const Scan& scan, const VolumeGrid& grid, const FuseOptions& options,
                     FuseStats* stats = nullptr);

// Converts a stored 16-bit depth image to metres (0 stays 0 = no data).
cv::Mat depth_to_metres(const cv::Mat& depth_u16, double depth_scale);

}  // namespace skelseg
