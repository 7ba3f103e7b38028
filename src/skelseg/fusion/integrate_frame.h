// Integrates one depth frame (and optionally its colour frame) into a TSDF volume,
// KinectFusion style, with a projective distance.
//
// In : volume      a TsdfVolume (see make_volume), updated in place.
//      depth_m     CV_32FC1, depth along the camera's z in metres, size = depth_intrinsics;
//                  0, NaN, inf or values outside [min_depth, max_depth] mean "no data".
//      depth_intrinsics, camera_to_world   the depth camera (pose maps camera -> world, m).
//      color_rgb   CV_8UC3 RGB image of the colour camera, or empty (no colour update).
//      color_intrinsics, depth_to_color    the colour camera; depth_to_color maps a point
//                  from the depth camera's frame into the colour camera's frame.
// Out: for every voxel whose centre projects (nearest pixel) onto a valid depth d with
//      sdf = d - z >= -truncation (z = the centre's depth in the camera), the observation
//      min(sdf, truncation) is averaged into tsdf with weight 1 per frame:
//        tsdf' = tsdf + (obs - tsdf) / (w + 1)  (unchanged when obs == tsdf, in float),
//        w' = min(w + 1, max_weight);
//      Colour, from observations near the surface only (|sdf| < truncation: in free space
//      the pixel shows a surface farther away, e.g. the floor behind a silhouette), away
//      from depth silhouettes (see color_silhouette_margin), and where
//      the centre projects into the colour image, is averaged with its own weight cw:
//        rgb' = round((rgb * cw + rgb_obs) / (cw + 1)),  cw' = min(cw + 1, max_weight).
//      Voxels never observed keep tsdf = +truncation, weight 0, colour 0, colour weight 0.
//      Colour is stored as bytes, so once cw is large an observation that differs from the
//      average by less than (cw + 1) / 2 levels no longer moves it (a known limit).
//
// Threading: TBB parallel_for over 8^3 voxel blocks. Each voxel is written by exactly one
// task and its maths do not depend on the partition, so the result is bit-identical for
// any thread count. Blocks are culled with conservative tests only (the whole block
// projects outside the image, or lies more than truncation behind every valid depth of
// its image footprint); blocks whose footprint is all valid depth at least truncation
// beyond the block get the free-space update (+truncation) without projecting each voxel.
// Either way the result equals the brute-force loop over all voxels.
// Lens distortion: when an intrinsics object has distortion, projection goes through
// Intrinsics::project (a slower, unculled path); otherwise a fast pinhole path is used,
// rows of 8 voxels at a time, in AVX2 when the CPU has it (chosen at run time) or in
// branch-free scalar code otherwise: the same IEEE operations in the same order, so the
// same bits on every x86-64 machine.
//
// Errors: a depth image of the wrong type or size, or a colour image of the wrong type
// or size, throws InputError naming the image (field "depth" / "color"); the caller,
// which knows the file, should rethrow it with the path.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "skelseg/core/camera.h"
#include "skelseg/core/volume.h"

namespace skelseg {

struct FuseOptions {
  // Truncation distance in voxels. The paper fuses a 0.25 m cube at 128^3 (about 2 mm
  // voxels); 4 voxels (about 8 mm) is "a few voxels": wide enough to absorb depth noise
  // of a consumer sensor at half a metre, narrow enough to keep thin toy parts (ears,
  // fingers a centimetre thick) from being swallowed by the free space of the far side.
  double truncation_voxels = 4.0;
  // Cap of the running-average weight. Without a cap the average freezes after many
  // frames (a new observation moves it by 1/(w+1)), so late frames that see a part
  // better, or a slightly drifted pose, could not correct it; 64 keeps every frame's
  // influence at least 1/65 while averaging out sensor noise over dozens of views.
  float max_weight = 64.0f;
  // Depth values outside [min_depth, max_depth] (m) are ignored, as no data.
  double min_depth = 0.05;
  double max_depth = 4.0;
  // Average colour from color_rgb into the volume (when the image is not empty).
  bool integrate_color = true;
  // Colour is not taken from depth pixels within this many pixels (Chebyshev) of a depth
  // silhouette (a 4-neighbour invalid or more than truncation away): there pixels straddle
  // the edge, and a colour camera beside the depth camera sees past the object onto the
  // background. 2 pixels covers a few centimetres of baseline at half a metre; -1 = off.
  int color_silhouette_margin = 2;
  // TBB grain size in 8^3 blocks; 0 = let TBB choose (auto_partitioner). Like the
  // grain-size knob of OpenVDB's tools: it never changes the result, only scheduling.
  int grain = 0;

  // Throws InputError (field = the option's name) when an option is out of range.
  void check() const;
};

// A volume over grid with every voxel unobserved (tsdf = +truncation, weight 0,
// colour 0), truncation = truncation_voxels * voxel_size.
TsdfVolume make_volume(const VolumeGrid& grid, const FuseOptions& options);

void integrate_frame(TsdfVolume& volume, const cv::Mat& depth_m, const Intrinsics& depth_intrinsics,
                     const Eigen::Isometry3d& camera_to_world, const cv::Mat& color_rgb,
                     const Intrinsics& color_intrinsics, const Eigen::Isometry3d& depth_to_color,
                     const FuseOptions& options);

}  // namespace skelseg
