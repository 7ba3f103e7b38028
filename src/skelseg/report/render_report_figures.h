// The pictures of report.html (issue 5 item 4), rendered by the project's software
// rasteriser (render/render_mesh.h) into PNG: the four sections of render_mesh_views.h,
// render_removed_voxels.h, render_node_frames.h and render_test_poses.h, side by side.
// (The built-in pipeline runs them as four stages, each cached on what it reads.)
//
// In : the job's rig (separated mesh, joints, skin), cleaned volume, surface colours (its
//      removed observed voxels: cleanup/extract_surface_colors.h), solid
//      index, segmentation, scan, annotations, 3D skeleton (world) and world_to_model.
// Out: the report's figure sections, in page order:
//   1. "Mesh coloured by bone": front, side and top views, and a legend of bone colours.
//   2. "Removed and cut voxels": x-ray views over the mesh of the observed surfaces at or
//      below the ground cut (floor, underside), the interior artefacts removed (observed
//      free, yet unreachable from outside), and the voxels on either side of a cut.
//   3. "Nodes on the annotated frames": the frames with the most clicks (up to
//      options.node_frames), each click as a ring and each triangulated node reprojected
//      as a dot labelled with its name and that click's reprojection error (px).
//   4. "Test poses": the rig at rest and in the named poses (skin/named_poses.h), one
//      scale for all, joints drawn.
// A colour frame that cannot be read is shown as a blank square with a caption saying why
// (the report must not fail over a picture); everything else is deterministic.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "skelseg/cleanup/clean_volume.h"
#include "skelseg/cleanup/extract_surface_colors.h"
#include "skelseg/core/annotations.h"
#include "skelseg/core/rig.h"
#include "skelseg/core/scan.h"
#include "skelseg/distance/register_distance_stages.h"
#include "skelseg/segment/register_segment_stages.h"
#include "skelseg/report/report_figure_options.h"
#include "skelseg/report/report_html.h"
#include "skelseg/skeleton/build_skeleton.h"

namespace skelseg {

struct ReportFigureInputs {
  const Rig& rig;
  const CleanVolume& clean;
  const SurfaceColors& colors;
  const SolidIndex& index;
  const Segmentation& segmentation;
  const Scan& scan;
  const Annotations& annotations;
  const Skeleton3d& skeleton;
  Eigen::Isometry3d world_to_model;
};

std::vector<ReportSection> render_report_figures(const ReportFigureInputs& in,
                                                 const ReportFigureOptions& options = {});

}  // namespace skelseg
