// Report section 4, "Test poses": the rig at rest (as scanned) and in the named poses
// (skin/named_poses.h) by linear blend skinning with the exported weights, front view, one
// scale for all, joints drawn: the effect of node sizes on the animation at a glance.
//
// In : the rig (mesh, joints, skin; model frame, m), options.image_size.
// Out: one ReportSection of a PNG figure per pose; deterministic for any thread count.
#pragma once

#include "skelseg/core/rig.h"
#include "skelseg/report/report_figure_options.h"
#include "skelseg/report/report_html.h"

namespace skelseg {

ReportSection render_test_poses(const Rig& rig, const ReportFigureOptions& options = {});

}  // namespace skelseg
