// Report section "Texture": the baked texture next to the photos, and how close it is.
//
// In : the scan, the textured rig (model frame, m), world -> model, the depth tolerance
//      (m) for telling the toy's pixels (photo_color_error.h), how many frames to measure
//      (evenly spread over the colour frames), options.image_size.
// Out: TextureViews: the section (for up to three of the measured frames, one figure of
//      three panels cropped to the toy: the photo, the mesh rendered from that camera with
//      its texture, and with its vertex colours; then the atlas, scaled to image_size) and
//      the measurement over the measured frames. A rig without a texture gets a section
//      that says so, with the vertex colours measured alone.
// Errors: the InputErrors of reading the frames.
#pragma once

#include <Eigen/Geometry>

#include "skelseg/core/rig.h"
#include "skelseg/core/scan.h"
#include "skelseg/report/report_figure_options.h"
#include "skelseg/report/report_html.h"
#include "skelseg/texture/photo_color_error.h"

namespace skelseg {

struct TextureReport {
  ReportSection section;
  PhotoColorError error;
  size_t frames_measured = 0;
};

TextureReport render_texture_views(const Scan& scan, const Rig& rig, const Eigen::Isometry3d& world_to_model,
                                   double depth_tolerance_m, size_t frames, const ReportFigureOptions& options = {});

}  // namespace skelseg
