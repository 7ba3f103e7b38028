// The ground plane of a job from its annotations (FORMATS.md section 2, "ground").
//
// In : annotations (ground: clicks, points or plane), the scan, options.
// Out: GroundPlane (see fit_ground_plane.h), normal towards the scan's cameras
//      (the depth cameras' centres, ScanFrame::camera_to_world).
//   clicks: each is lifted through its frame's depth (load_depth, once per frame) with
//     lift_click, then fit_ground_plane; inlier/rejected indices are click indices.
//   points: fit_ground_plane on them.
//   plane : the given plane, oriented towards the cameras, rms 0, no inliers.
// Errors name the annotations file and the field (/ground/clicks, /ground/points,
//   /ground/plane, or the click's own pointer for a click without depth).
#pragma once

#include "skelseg/cleanup/fit_ground_plane.h"
#include "skelseg/cleanup/lift_click.h"
#include "skelseg/core/annotations.h"
#include "skelseg/core/scan.h"

namespace skelseg {

GroundPlane ground_plane_from_annotations(const Annotations& annotations, const Scan& scan,
                                          const GroundPlaneOptions& options = {},
                                          const LiftOptions& lift = {});

}  // namespace skelseg
