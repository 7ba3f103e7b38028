// What a job will need in memory, estimated before it allocates anything, from the
// volume resolution, the frames' image sizes and count, and the skeleton's size.
//
// In : the scan (intrinsics, frames, volume hint), the annotations (nodes), the
//      pipeline and its resolved stage options (the largest `volume.resolution` any
//      of its stages reads, or the scan's hint where a stage uses it), and the names
//      of the config file and scan for messages.
// Out: JobMemoryEstimate, bytes per part and in total, and which input sets the
//      largest part (file and field), so a refusal names what to change.
// Model (bytes; fitted to the peak RSS of runs on the synthetic scans, 64^3..256^3,
// 24-36 frames of 160x120..640x480, 10,000 frames at 32^3, with a margin of ~30%:
// tests/test_job_limits.cpp checks the estimate stays above the measured peak):
//   process    140 MB: the program, its libraries and thread pools (~105 MB measured)
//   volume     44 B per voxel: the fused TSDF (tsdf, weight, colour, colour weight:
//              15 B), the cleaned volume and its masks, the clean-up's and meshing's
//              scratch, and the mesh, which grows with the surface (33-45 B measured)
//   frames     6 frames in flight (4 decoding for fusion, 2 read by other stages),
//              each 6 B per depth pixel (16-bit image and metres) and 6 B per colour
//              pixel (decoded and converted)
//   per frame  4 kB each (the parsed scan.json, poses, paths, report rows; ~2 kB measured)
//   skeleton   4 kB per node (clicks, triangulation, bone shapes, report)
// The bone fields (4 B per solid voxel and bone) depend on the solid, which is not
// known yet: the distance stage checks them against what is left of the budget
// (StageContext::memory_budget).
#pragma once

#include <cstdint>
#include <string>

#include "skelseg/core/annotations.h"
#include "skelseg/core/scan.h"
#include "skelseg/pipeline/read_pipeline.h"
#include "skelseg/pipeline/resolve_stage_options.h"

namespace skelseg {

struct JobMemoryEstimate {
  uint64_t process_bytes = 0;
  uint64_t volume_bytes = 0;
  uint64_t frame_bytes = 0;     // frames in flight plus the per-frame records
  uint64_t skeleton_bytes = 0;
  int resolution = 0;           // voxels per edge of the largest volume (0: none)
  std::string resolution_file;  // where the resolution comes from, for messages
  std::string resolution_field;
  std::string resolution_text;  // the resolution as written (a value beyond int's range is
                                // estimated at int's limit but named as given)
  // Saturating: parts near 2^64 (a resolution near int's limit) must not wrap the sum.
  uint64_t total() const {
    uint64_t sum = 0;
    for (uint64_t part : {process_bytes, volume_bytes, frame_bytes, skeleton_bytes})
      sum = part > UINT64_MAX - sum ? UINT64_MAX : sum + part;
    return sum;
  }
};

JobMemoryEstimate estimate_job_memory(const Scan& scan, const Annotations& annotations,
                                      const Pipeline& pipeline, const StageOptions& options,
                                      const std::string& config_file);

}  // namespace skelseg
