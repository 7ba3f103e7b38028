// Report section 2, "Removed and cut voxels": x-ray views over the mesh in light grey of
// the observed surfaces at or below the ground cut (floor, underside; side view, fitted to
// the mesh and the floor), the interior artefacts removed (observed free, yet unreachable
// from outside; front view) and the solid voxels on either side of a cut (front view).
//
// In : the mesh (model frame, m), the cleaned volume's grid, the surface colours (their
//      ground_observed and filled_observed_free voxels: extract_surface_colors.h), the
//      solid index and segmentation (cut_mask), world_to_model, options.image_size.
// Out: one ReportSection of three PNG figures, each captioned with its voxel count.
// Errors: InternalError when the volumes' grids differ (a caller bug).
#pragma once

#include <Eigen/Geometry>

#include "skelseg/cleanup/clean_volume.h"
#include "skelseg/cleanup/extract_surface_colors.h"
#include "skelseg/core/mesh.h"
#include "skelseg/distance/register_distance_stages.h"
#include "skelseg/segment/register_segment_stages.h"
#include "skelseg/report/report_figure_options.h"
#include "skelseg/report/report_html.h"

namespace skelseg {

ReportSection render_removed_voxels(const Mesh& mesh, const CleanVolume& clean, const SurfaceColors& colors,
                                    const SolidIndex& index, const Segmentation& segmentation,
                                    const Eigen::Isometry3d& world_to_model, const ReportFigureOptions& options = {});

}  // namespace skelseg
