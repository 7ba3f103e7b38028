// Report section 3, "Nodes on the annotated frames": the colour frames with the most clicks
// (up to options.node_frames; ties to the lower frame), each cropped to its marks and
// scaled to at most options.frame_width: every click as a ring, every triangulated node
// projected back as a dot labelled with its name and that click's reprojection error (px).
//
// In : the scan (colour frames, intrinsics, poses), the annotations' clicks, the 3D
//      skeleton (world: node names, positions and reprojection errors; radii are not
//      read, so a radius edit leaves this section as it was).
// Out: one ReportSection. A frame that cannot be read is shown as a blank square with a
//      caption saying why (the report must not fail over a picture).
#pragma once

#include "skelseg/core/annotations.h"
#include "skelseg/core/scan.h"
#include "skelseg/report/report_figure_options.h"
#include "skelseg/report/report_html.h"
#include "skelseg/skeleton/build_skeleton.h"

namespace skelseg {

ReportSection render_node_frames(const Scan& scan, const Annotations& annotations, const Skeleton3d& skeleton,
                                 const ReportFigureOptions& options = {});

}  // namespace skelseg
